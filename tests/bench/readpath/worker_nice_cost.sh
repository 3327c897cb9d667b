#!/usr/bin/env bash
# What niced simulation workers cost a simulation (issue 18): the same deposition run on a daemon
# with one worker at --worker-nice 0 and at --worker-nice N, alternated ROUNDS times, with no
# HTTP load. Prints one RESULT line per run: the job's wall time, its particle-steps/s, and the
# worker's CPU time over that wall time (1.0: it had a core to itself). Niceness weighs only
# threads that compete for a core, so on an otherwise idle machine the two should not differ;
# on a loaded one the niced run yields to the other load, and the CPU share says by how much.
#
# Usage: tests/bench/readpath/worker_nice_cost.sh BUILD_DIR [--nice N] [--rounds R] [--particles P] [--sim-time S]
set -euo pipefail
build=${1:?usage: worker_nice_cost.sh BUILD_DIR [--nice N] [--rounds R] [--particles P] [--sim-time S]}
shift
nice_n=10 rounds=2 particles=200 sim_time=0.004
while [ $# -gt 0 ]; do
  case $1 in
    --nice) nice_n=$2; shift 2 ;;
    --rounds) rounds=$2; shift 2 ;;
    --particles) particles=$2; shift 2 ;;
    --sim-time) sim_time=$2; shift 2 ;;
    *) echo "unknown option $1"; exit 2 ;;
  esac
done
work=$(mktemp -d /tmp/adhpack-nicecost-XXXXXX)
pid=""
stop_daemon() {
  if [ -n "$pid" ]; then kill "$pid" 2>/dev/null || true; wait "$pid" 2>/dev/null || true; pid=""; fi
}
trap 'stop_daemon; rm -rf "$work"' EXIT
clk=$(getconf CLK_TCK)

# run_once NICE SEED: one deposition on a fresh daemon; prints its RESULT line.
run_once() {
  local n=$1 seed=$2 data="$work/n$1-s$2" port id state wall rate tid ticks
  mkdir -p "$data"
  port=$(python3 -c 'import random; print(random.randint(20000, 60000))')
  "$build/server/adhpackd" serve --listen 127.0.0.1:$port --data "$data" --workers 1 --worker-nice "$n" \
    --log-level warn >>"$data/daemon.log" 2>&1 &
  pid=$!
  for _ in $(seq 300); do curl -sf http://127.0.0.1:$port/readyz >/dev/null && break; sleep 0.1; done
  id=$(curl -sf -X POST "http://127.0.0.1:$port/v1/jobs" -H 'Content-Type: application/json' \
    -d "{\"scene\":\"deposition\",\"seed\":$seed,\"particles\":{\"count\":$particles},\"fidelity\":{\"preset\":\"draft\"},\"deposition\":{\"adhesion_number\":10,\"max_sim_time_s\":$sim_time}}" |
    python3 -c 'import json,sys; print(json.load(sys.stdin)["id"])')
  tid=""
  while :; do
    for t in /proc/$pid/task/*; do grep -q '^adh-worker-0$' "$t/comm" 2>/dev/null && tid=$(basename "$t"); done
    ticks=$(awk '{print $14 + $15}' "/proc/$pid/task/$tid/stat" 2>/dev/null || echo "$ticks")
    state=$(curl -sf "http://127.0.0.1:$port/v1/jobs/$id" | python3 -c 'import json,sys; print(json.load(sys.stdin)["state"])')
    case $state in succeeded|failed|cancelled) break ;; esac
    sleep 0.2
  done
  wall=$(curl -sf "http://127.0.0.1:$port/metrics" | awk '/^adhpack_job_duration_seconds_sum/ {print $2}')
  rate=$(curl -sf "http://127.0.0.1:$port/metrics" | awk '/^adhpack_last_job_particle_steps_per_second/ {print $2}')
  echo "RESULT worker_nice=$n seed=$seed state=$state wall_s=$wall particle_steps_per_s=$rate" \
    "cpu_share=$(python3 -c "print(round($ticks / $clk / $wall, 3))") load=$(cut -d' ' -f1 /proc/loadavg)"
  stop_daemon
}

echo "worker niceness cost: $particles spheres, draft, $sim_time s simulated, worker_nice 0 against $nice_n, $rounds rounds"
echo "machine: $(nproc) cores, load average $(cut -d' ' -f1-3 /proc/loadavg) at start"
for r in $(seq "$rounds"); do
  run_once 0 "$r"
  run_once "$nice_n" "$r"
done
