#!/usr/bin/env bash
# The read path under load (issue 18): GET /v1/results?limit=100 and GET /v1/eos with N stored
# results (default 1e5) and two jobs running on the daemon's two workers, driven by wrk at a few
# connection counts. Prints one RESULT line per (build, cache, route, connections): requests/s,
# p50 and p99 latency, non-2xx answers and socket errors.
#
# Usage: tests/bench/readpath/read_path.sh BUILD_DIR [options]
#   --results N        stored results (default 100000)
#   --duration S       seconds of wrk per point (default 10)
#   --connections "A B" connection counts (default "16 64 256")
#   --baseline DIR     also measure another build (e.g. main's), on a ledger its own seeder fills
#   --no-cache-too     also measure BUILD_DIR with --no-response-cache (the cache's share)
#   --also "FLAGS"     also measure BUILD_DIR with these serve flags (repeatable; e.g. "--worker-nice 0")
# Every daemon listens on a random loopback port in 20000-60000 and is stopped (by its PID) at
# the end, with its data directory removed.
set -euo pipefail
build=${1:?usage: read_path.sh BUILD_DIR [--results N] [--duration S] [--connections "A B"] [--baseline DIR] [--no-cache-too] [--also FLAGS]}
shift
n=100000 duration=10 conns="16 64 256" baseline="" nocache=0 also=()
while [ $# -gt 0 ]; do
  case $1 in
    --results) n=$2; shift 2 ;;
    --duration) duration=$2; shift 2 ;;
    --connections) conns=$2; shift 2 ;;
    --baseline) baseline=$2; shift 2 ;;
    --no-cache-too) nocache=1; shift ;;
    --also) also+=("$2"); shift 2 ;;
    *) echo "unknown option $1"; exit 2 ;;
  esac
done
command -v wrk >/dev/null || { echo "wrk is not installed (apt-get install wrk)"; exit 2; }
max_conns=$(echo $conns | tr ' ' '\n' | sort -n | tail -1)

work=$(mktemp -d /tmp/adhpack-readpath-XXXXXX)
pid=""
stop_daemon() {
  if [ -n "$pid" ]; then kill "$pid" 2>/dev/null || true; wait "$pid" 2>/dev/null || true; pid=""; fi
}
trap 'stop_daemon; rm -rf "$work"' EXIT

# start_daemon BUILD DATA [FLAGS...]: serve on a random loopback port, two workers, and make sure
# two long depositions are running (queued once; a restart re-queues and runs them again).
start_daemon() {
  local b=$1 data=$2
  shift 2
  port=$(python3 -c 'import random; print(random.randint(20000, 60000))')
  "$b/server/adhpackd" serve --listen 127.0.0.1:$port --data "$data" --workers 2 --log-level warn "$@" \
    >>"$data/daemon.log" 2>&1 &
  pid=$!
  for _ in $(seq 300); do curl -sf http://127.0.0.1:$port/readyz >/dev/null && break; sleep 0.1; done
  curl -sf http://127.0.0.1:$port/readyz >/dev/null || { echo "daemon did not start:"; cat "$data/daemon.log"; exit 1; }
  keep_two_running
}

running_jobs() {
  curl -sf "http://127.0.0.1:$port/v1/jobs?state=running" | python3 -c 'import json,sys; print(len(json.load(sys.stdin)["items"]))'
}
# A 1000-sphere standard deposition on each worker (minutes each, as a lab's runs are); a new
# seed for each one that has finished since.
seed_no=0
keep_two_running() {
  local queued
  queued=$(curl -sf "http://127.0.0.1:$port/v1/jobs?state=queued" | python3 -c 'import json,sys; print(len(json.load(sys.stdin)["items"]))')
  for _ in $(seq $((2 - $(running_jobs) - queued))); do
    seed_no=$((seed_no + 1))
    curl -sf -X POST "http://127.0.0.1:$port/v1/jobs?force=true" -H 'Content-Type: application/json' \
      -d "{\"scene\":\"deposition\",\"seed\":$seed_no,\"particles\":{\"count\":1000,\"radius_um\":5},\"deposition\":{\"adhesion_number\":5},\"fidelity\":{\"preset\":\"standard\"}}" >/dev/null
  done
  for _ in $(seq 100); do
    [ "$(running_jobs)" = 2 ] && return
    sleep 0.1
  done
}

# measure LABEL: wrk against both routes at each connection count.
measure() {
  local label=$1 route c out rps p50 p99 non2xx errs
  for route in "/v1/results?limit=100" "/v1/eos"; do
    curl -sf "http://127.0.0.1:$port$route" >/dev/null  # the first answer (a cache fills here)
    for c in $conns; do
      keep_two_running
      out=$(wrk -t2 -c"$c" -d"${duration}s" --latency "http://127.0.0.1:$port$route")
      rps=$(echo "$out" | awk '/Requests\/sec/ {print $2}')
      p50=$(echo "$out" | awk '$1 == "50%" {print $2}')
      p99=$(echo "$out" | awk '$1 == "99%" {print $2}')
      non2xx=$(echo "$out" | awk '/Non-2xx/ {print $NF}')
      errs=$(echo "$out" | awk '/Socket errors/ {print $0}' | sed 's/.*Socket errors: //')
      running=$(running_jobs)
      echo "RESULT $label route=$route connections=$c requests_per_s=$rps p50=$p50 p99=$p99" \
        "non_2xx=${non2xx:-0} running_jobs=$running socket_errors=${errs:-none} load=$(cut -d' ' -f1 /proc/loadavg)"
    done
  done
}

# seed BUILD DATA: N results in a fresh ledger, through that build's own schema.
seed() {
  mkdir -p "$2"
  "$1/tests/bench/server/adh_bench_seed_results" "$2" "$n" >/dev/null
}

echo "read path: $n stored results, two jobs running, wrk -t2 ${duration}s at connections: $conns"
echo "machine: $(nproc) cores, load average $(cut -d' ' -f1-3 /proc/loadavg) at start"
if [ -n "$baseline" ]; then
  seed "$baseline" "$work/baseline"
  # The baseline may predate --max-connections: it gets its own limits.
  start_daemon "$baseline" "$work/baseline"
  measure "build=baseline cache=none"
  stop_daemon
fi
seed "$build" "$work/new"
limits=(--max-connections $((max_conns + 64)) --max-connections-per-client $((max_conns + 16)))
if [ "$nocache" = 1 ]; then
  start_daemon "$build" "$work/new" "${limits[@]}" --no-response-cache
  measure "build=new cache=off"
  stop_daemon
fi
for flags in "${also[@]}"; do
  # shellcheck disable=SC2086  # FLAGS is a list of words
  start_daemon "$build" "$work/new" "${limits[@]}" $flags
  measure "build=new cache=on flags=${flags// /_}"
  stop_daemon
done
start_daemon "$build" "$work/new" "${limits[@]}"
measure "build=new cache=on"
curl -sf "http://127.0.0.1:$port/metrics" | grep response_cache || true
stop_daemon
