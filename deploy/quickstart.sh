#!/usr/bin/env bash
# Quickstart on a fresh Debian 12 machine: install the dependencies, build Release into build/,
# start adhpackd on loopback, run a small demo sweep over the adhesion number Ad with the
# `adhpack` client, and print the phi/Z table, the EOS beside the stored runs and the MLP check.
#
#   bash deploy/quickstart.sh                 # PORT=8080, data in ~/.local/share/adhpack
#   PORT=9090 ADHPACK_DATA=/tmp/adh bash deploy/quickstart.sh
#   SKIP_DEPS=1 bash deploy/quickstart.sh     # dependencies already installed
#
# The demo: 3 values of Ad, draft fidelity, 60 spheres, capped at 0.3 ms of simulated time
# (examples/demo-sweep.json) -- a couple of minutes on two cores. Capped runs report
# settled:false: they show the workflow, not converged packings.
set -euo pipefail

cd "$(dirname "${BASH_SOURCE[0]}")/.."
PORT="${PORT:-8080}"
DATA="${ADHPACK_DATA:-$HOME/.local/share/adhpack}"
JOBS="${JOBS:-2}"
SWEEP="${SWEEP:-examples/demo-sweep.json}"

if [ "${SKIP_DEPS:-0}" != "1" ]; then
  bash deploy/install-deps.sh
fi

cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DADH_BUILD_SERVER=ON -DADH_BUILD_CLIENT=ON -DADH_SKIP_MODULES=
cmake --build build -j"$JOBS" --target adhpackd adhpack

ADHPACKD=build/server/adhpackd
ADHPACK=build/client/adhpack
export ADHPACK_URL="http://127.0.0.1:${PORT}"

mkdir -p "$DATA"
LOG="$DATA/quickstart-adhpackd.log"
"$ADHPACKD" serve --data "$DATA" --listen "127.0.0.1:${PORT}" >"$LOG" 2>&1 &
DAEMON_PID=$!
stop_daemon() {
  if kill -0 "$DAEMON_PID" 2>/dev/null; then
    kill -TERM "$DAEMON_PID" 2>/dev/null || true
    wait "$DAEMON_PID" 2>/dev/null || true
  fi
}
trap stop_daemon EXIT
trap 'exit 130' INT TERM

echo "waiting for adhpackd on $ADHPACK_URL (log: $LOG) ..." >&2
for _ in $(seq 1 100); do
  if ! kill -0 "$DAEMON_PID" 2>/dev/null; then
    echo "adhpackd exited at start:" >&2
    tail -n 20 "$LOG" >&2
    exit 1
  fi
  if "$ADHPACK" --timeout 2 health >/dev/null 2>&1; then break; fi
  sleep 0.2
done
"$ADHPACK" health

echo >&2
echo "== demo sweep: $SWEEP ==" >&2
"$ADHPACK" sweep "$SWEEP" --wait

echo
echo "== phi and Z of the stored deposition runs (adhpack results) =="
"$ADHPACK" results --scene deposition
echo
echo "== the EOS beside the stored runs (adhpack eos) =="
"$ADHPACK" eos --points 9
echo
echo "== the maximal loose packing check (adhpack mlp) =="
"$ADHPACK" mlp
echo
echo "Plots: $ADHPACK plot ad -o phi_z_vs_ad.svg; $ADHPACK plot eos -o eos.svg; $ADHPACK plot phase -o phase.svg" >&2
