#!/usr/bin/env bash
# Quickstart on a fresh Debian 12 machine: install the dependencies, build Release into build/,
# start adhpackd on loopback, run a small demo sweep over the adhesion number Ad with the
# `adhpack` client, and print the phi/Z table, the EOS beside the stored runs and the MLP check.
#
#   bash deploy/quickstart.sh                 # port 8080 (another free one if 8080 is taken), data in ~/.local/share/adhpack
#   PORT=9090 ADHPACK_DATA=/tmp/adh bash deploy/quickstart.sh   # a PORT you name must be free, or it stops
#   SKIP_DEPS=1 bash deploy/quickstart.sh     # dependencies already installed
#   SKIP_BUILD=1 BUILD_DIR=build ...          # binaries already built in BUILD_DIR
#   BUILD_DIR=build-x SWEEP=my-sweep.json ... # another build directory, another sweep
#   PREFERRED_PORT=9191 ...                   # the port tried first when PORT is not given (8080)
#
# The demo: 4 values of Ad, draft fidelity, 100 spheres of 1 um in a 5 r_p box entering through the
# inlet (examples/demo-sweep.json) -- well under a minute on two cores once built; every run settles
# and reports phi and Z. It is a smoke test of the whole path, not the paper's scale (1000 spheres,
# L = 20 r_p: docs/reproduction.md). The script installs only what the demo needs
# (install-deps.sh --demo), starts its own daemon, checks that it is that daemon which answers
# (never one already running on the port), writes the plots, ends with a short summary, and stops
# the daemon.
set -euo pipefail

cd "$(dirname "${BASH_SOURCE[0]}")/.."
PORT_GIVEN="${PORT:-}"
PORT="${PORT:-${PREFERRED_PORT:-8080}}"
DATA="${ADHPACK_DATA:-$HOME/.local/share/adhpack}"
JOBS="${JOBS:-2}"
SWEEP="${SWEEP:-examples/demo-sweep.json}"
BUILD="${BUILD_DIR:-build}"

echo "adhpack quickstart: installs the build packages (skip with SKIP_DEPS=1), builds adhpackd and adhpack" >&2
echo "(the first build is the longest part: about 4 minutes on two idle cores, 263 s in all from a fresh" >&2
echo "clone with the packages installed; later runs reuse it), then runs 4 small depositions (under a" >&2
echo "minute) and prints a summary." >&2
if [ "${SKIP_DEPS:-0}" != "1" ]; then
  bash deploy/install-deps.sh --demo
fi

if [ "${SKIP_BUILD:-0}" != "1" ]; then
  cmake -S . -B "$BUILD" -G Ninja -DCMAKE_BUILD_TYPE=Release -DADH_BUILD_SERVER=ON -DADH_BUILD_CLIENT=ON -DADH_SKIP_MODULES=
  cmake --build "$BUILD" -j"$JOBS" --target adhpackd adhpack
fi

case "$BUILD" in /*) ;; *) BUILD="$PWD/$BUILD" ;; esac  # the hints at the end work from any directory
ADHPACKD="$BUILD/server/adhpackd"
ADHPACK="$BUILD/client/adhpack"

port_busy() { (exec 3<>"/dev/tcp/127.0.0.1/$1") 2>/dev/null; }
LISTEN_PORT="$PORT"
if port_busy "$PORT"; then
  if [ -n "${PORT_GIVEN:-}" ]; then
    echo "error: 127.0.0.1:$PORT is already in use (another adhpackd or another server); choose another PORT" >&2
    exit 1
  fi
  echo "127.0.0.1:$PORT is already in use; the demo daemon takes a free port instead" >&2
  LISTEN_PORT=0  # the kernel picks one; the daemon's log says which
fi

mkdir -p "$DATA"
DATA="$(cd "$DATA" && pwd)"
LOG="$DATA/quickstart-adhpackd.log"
: >"$LOG"
"$ADHPACKD" serve --data "$DATA" --listen "127.0.0.1:${LISTEN_PORT}" >"$LOG" 2>&1 &
DAEMON_PID=$!
DAEMON_UP=0
stop_daemon() {
  if kill -0 "$DAEMON_PID" 2>/dev/null; then
    kill -TERM "$DAEMON_PID" 2>/dev/null || true
    wait "$DAEMON_PID" 2>/dev/null || true
    if [ "$DAEMON_UP" = 1 ]; then
      echo >&2
      echo "stopped the demo adhpackd (pid $DAEMON_PID, $ADHPACK_URL). Its data stays in $DATA" >&2
      echo "(database adhpack.sqlite, snapshots/, log quickstart-adhpackd.log). To look at it again:" >&2
      echo "  $ADHPACKD serve --data $DATA --listen 127.0.0.1:$PORT &" >&2
      echo "  ADHPACK_URL=http://127.0.0.1:$PORT $ADHPACK results --scene deposition" >&2
    fi
  fi
}
trap stop_daemon EXIT
trap 'exit 130' INT TERM

# It must be this daemon that answers: wait for its own "listening on HOST:PORT" line while its
# process is alive, and take the URL from that line (a daemon already on the port would answer a
# health check just as well, and the demo's jobs would go into its database).
echo "starting adhpackd (data: $DATA, log: $LOG) ..." >&2
BOUND=""
for _ in $(seq 1 150); do
  if ! kill -0 "$DAEMON_PID" 2>/dev/null; then
    echo "error: adhpackd exited at start (nothing was submitted anywhere):" >&2
    tail -n 20 "$LOG" >&2
    exit 1
  fi
  BOUND=$(sed -n 's/.*listening on \(127\.0\.0\.1:[0-9][0-9]*\).*/\1/p' "$LOG" | head -n 1)
  [ -n "$BOUND" ] && break
  sleep 0.2
done
if [ -z "$BOUND" ]; then
  echo "error: adhpackd (pid $DAEMON_PID) did not report listening within 30 s; see $LOG" >&2
  exit 1
fi
PORT="${BOUND##*:}"
export ADHPACK_URL="http://$BOUND"
DAEMON_UP=1
"$ADHPACK" --timeout 5 health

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
PLOTS="$DATA/plots"
mkdir -p "$PLOTS"
"$ADHPACK" plot ad -o "$PLOTS/phi_z_vs_ad.svg"
"$ADHPACK" plot eos -o "$PLOTS/eos.svg"
"$ADHPACK" plot phase -o "$PLOTS/phase.svg"
echo "plots: $PLOTS/phi_z_vs_ad.svg $PLOTS/eos.svg $PLOTS/phase.svg" >&2

# The summary a person reads: phi and Z per Ad with the preset's stated bound, whether each bed was
# measurable, and what the numbers are (and are not).
echo
echo "== in short =="
"$ADHPACK" results --scene deposition --csv | awk -F, '
  NR == 1 { for (i = 1; i <= NF; i++) col[$i] = i; next }
  { ad = $col["ad"]; printf "  Ad %-6s phi %.3f +- %s   Z %.2f%s\n", ad, $col["phi"], ($col["phi_fidelity_bound"] == "" ? "?" : $col["phi_fidelity_bound"]),
           $col["z_mean"], ($col["analysis_valid"] == "false" ? "   (not measurable: see adhpack results)" : "") }'
echo "  Higher Ad (stickier, slower landings) should give looser beds: lower phi and Z, toward the"
echo "  maximal loose packing at Z = 2, phi = 1/8 that the EOS above ends at (adhpack mlp: the fit's verdict)."
echo "  The bound after +- is the preset's measured fidelity error; one seed per point adds its own scatter."
echo "  This is a smoke test of 100-sphere beds, not the paper's scale: docs/reproduction.md has that."
