#!/usr/bin/env bash
# cmake --install BUILD into a temporary prefix and run what was installed. Fails with a message
# naming the step. Usage: install_test.sh BUILD_DIR SOURCE_DIR [CMAKE]
set -euo pipefail
build=${1:?build directory}
src=${2:?source directory}
cmake=${3:-cmake}
work=$(mktemp -d)
daemon_pid=""
cleanup() {
  if [ -n "$daemon_pid" ]; then kill "$daemon_pid" 2>/dev/null || true; wait "$daemon_pid" 2>/dev/null || true; fi
  rm -rf "$work"
}
trap cleanup EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
prefix="$work/prefix"

"$cmake" --install "$build" --prefix "$prefix" >"$work/install.log" || { cat "$work/install.log" >&2; fail "cmake --install"; }
for f in bin/adhpackd bin/adhpack; do [ -x "$prefix/$f" ] || fail "$f was not installed"; done
for f in share/doc/adhpack/README.md share/doc/adhpack/docs/physics.md share/doc/adhpack/docs/lab-admin.md \
         share/doc/adhpack/examples/adhpackd.example.json lib/systemd/system/adhpackd.service; do
  [ -f "$prefix/$f" ] || fail "$f was not installed"
done

# The installed binaries run: version, a one-shot job.
"$prefix/bin/adhpack" --version | grep -q '^adhpack ' || fail "adhpack --version"
echo '{"scene":"collision","collision":{"velocity_m_s":1.0}}' | "$prefix/bin/adhpackd" run - >"$work/run.json" \
  || fail "adhpackd run"
grep -q '"restitution"' "$work/run.json" || fail "adhpackd run printed no restitution: $(head -c 300 "$work/run.json")"

# The installed daemon serves, and the installed client reaches it.
"$prefix/bin/adhpackd" serve --listen 127.0.0.1:0 --data "$work/data" --workers 1 >"$work/daemon.log" 2>&1 &
daemon_pid=$!
url=""
for _ in $(seq 1 100); do
  bound=$(sed -n 's/.*listening on \(127\.0\.0\.1:[0-9][0-9]*\).*/\1/p' "$work/daemon.log" | head -n 1)
  if [ -n "$bound" ]; then url="http://$bound"; break; fi
  kill -0 "$daemon_pid" 2>/dev/null || { cat "$work/daemon.log" >&2; fail "the installed adhpackd exited at start"; }
  sleep 0.2
done
[ -n "$url" ] || fail "the installed adhpackd did not report listening"
"$prefix/bin/adhpack" --url "$url" health >"$work/health.out" || fail "adhpack health against the installed daemon"
"$prefix/bin/adhpack" --url "$url" --json submit - --wait <<<'{"scene":"collision","collision":{"velocity_m_s":0.5}}' \
  >"$work/submit.json" || fail "adhpack submit --wait against the installed daemon"
grep -q '"restitution"' "$work/submit.json" || fail "the daemon's result has no restitution"
kill "$daemon_pid"; wait "$daemon_pid" 2>/dev/null || true; daemon_pid=""

# The installed unit names the installed binary and docs; the source unit is written for the
# default prefix, /usr/local.
unit="$prefix/lib/systemd/system/adhpackd.service"
grep -q "^ExecStart=$prefix/bin/adhpackd serve " "$unit" || fail "the installed unit's ExecStart: $(grep ExecStart "$unit")"
for doc in $(sed -n 's/^Documentation=//p' "$unit"); do
  [ -f "${doc#file://}" ] || fail "the installed unit's Documentation= $doc does not exist"
done
grep -q '^ExecStart=/usr/local/bin/adhpackd serve ' "$src/deploy/adhpackd.service" || fail "deploy/adhpackd.service's ExecStart"
if grep -q '/usr/local' "$unit"; then fail "the installed unit still names /usr/local: $(grep -n /usr/local "$unit")"; fi

# Portable builds: ADH_NATIVE=OFF drops -march=native, ADH_MARCH names the CPU level (configure only).
for mode in off march; do
  args=(-DADH_NATIVE=OFF); [ "$mode" = march ] && args=(-DADH_MARCH=x86-64-v2)
  "$cmake" -S "$src" -B "$work/portable-$mode" -G Ninja -DADH_BUILD_TESTS=OFF "${args[@]}" >"$work/cfg-$mode.log" 2>&1 \
    || { tail -20 "$work/cfg-$mode.log" >&2; fail "configure with ${args[*]}"; }
  cc="$work/portable-$mode/compile_commands.json"
  if grep -q -- '-march=native' "$cc"; then fail "${args[*]} still compiles with -march=native"; fi
  if [ "$mode" = march ]; then grep -q -- '-march=x86-64-v2' "$cc" || fail "ADH_MARCH=x86-64-v2 did not reach the compiler"; fi
done
echo "installed into $prefix and ran adhpackd run, serve, adhpack health and submit; the unit names $prefix/bin/adhpackd"
