#!/usr/bin/env bash
# GET /v1/results under load: 10 000 stored results, two jobs running on the workers meanwhile.
# Prints requests/s and p99 latency (wrk --latency).
# Usage: tests/bench/server/results_load.sh BUILD_DIR [DURATION_S] [CONNECTIONS] [TARGET]
set -euo pipefail
build=${1:?build directory}
duration=${2:-10}
conns=${3:-16}
target=${4:-/v1/results?limit=100}
command -v wrk >/dev/null || { echo "wrk is not installed (apt-get install wrk)"; exit 2; }
data=$(mktemp -d /tmp/adhpack-bench-XXXXXX)
port=$(python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1])')
trap 'kill $pid 2>/dev/null || true; wait $pid 2>/dev/null || true; rm -rf "$data"' EXIT

"$build/tests/bench/server/adh_bench_seed_results" "$data" 10000
"$build/server/adhpackd" serve --listen 127.0.0.1:$port --data "$data" --workers 2 --log-level warn &
pid=$!
for _ in $(seq 100); do curl -sf http://127.0.0.1:$port/readyz >/dev/null && break; sleep 0.1; done

# Two long pull-off runs keep both workers busy during the measurement.
for seed in 1 2; do
  curl -sf -X POST http://127.0.0.1:$port/v1/jobs -H 'Content-Type: application/json' \
    -d "{\"scene\":\"pull_off\",\"seed\":$seed,\"pull_off\":{\"pull_steps\":10000000}}" >/dev/null
done
sleep 0.5
running=$(curl -sf "http://127.0.0.1:$port/v1/jobs?state=running" | python3 -c 'import json,sys; print(len(json.load(sys.stdin)["items"]))')

echo "GET $target: 10000 stored results, $running job(s) running, $conns connections, ${duration}s"
out=$(wrk -t2 -c"$conns" -d"${duration}s" --latency "http://127.0.0.1:$port$target")
echo "$out"
rps=$(echo "$out" | awk '/Requests\/sec/ {print $2}')
p99=$(echo "$out" | awk '$1 == "99%" {print $2}')
non2xx=$(echo "$out" | awk '/Non-2xx/ {print $NF}')
echo "RESULT requests_per_s=$rps p99=$p99 non_2xx=${non2xx:-0}"
