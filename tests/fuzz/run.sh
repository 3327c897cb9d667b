#!/usr/bin/env bash
# Builds the libFuzzer targets (clang-14, ASan + UBSan) and runs each for a bounded time on its
# seed corpus in tests/fuzz/corpus/<target>/. Fails if any target crashes, leaks, times out or
# breaks its contract; the input is then in $BUILD_DIR/fuzz/artifacts/ (add it to the corpus as
# a regression once fixed). Prints executions and executions/s per target.
#
#   tests/fuzz/run.sh [SECONDS_PER_TARGET]      (default 60)
#   BUILD_DIR=build-asan JOBS=2 SKIP_BUILD=1 TARGETS="query handler" tests/fuzz/run.sh 10
set -euo pipefail
cd "$(dirname "$0")/../.."
SECONDS_PER_TARGET=${1:-60}
BUILD_DIR=${BUILD_DIR:-build-asan}
JOBS=${JOBS:-2}
TARGETS=${TARGETS-job_spec sweep query handler bundle snapshot}  # TARGETS="" builds and runs none
# vptr is off: libfmt and spdlog come from Debian, built by gcc, and the vptr check reports
# their classes as of the wrong type across that boundary (a false positive, seen in daemon logs).
SAN_FLAGS="-fsanitize=address,undefined -fno-sanitize=vptr -fno-sanitize-recover=undefined -fno-omit-frame-pointer"

if [[ -z "${SKIP_BUILD:-}" ]]; then
  # One tree serves the fuzzers and the sanitizer run of the unit and server tests (.ci/run):
  # fuzzer-no-link only adds coverage counters, the gtest binaries keep their own main().
  cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14 \
    -DCMAKE_C_FLAGS="$SAN_FLAGS -fsanitize=fuzzer-no-link" -DCMAKE_CXX_FLAGS="$SAN_FLAGS -fsanitize=fuzzer-no-link" \
    -DCMAKE_EXE_LINKER_FLAGS="$SAN_FLAGS" -DADH_FUZZ=ON -DADH_SKIP_MODULES= \
    -DADH_BUILD_SERVER=ON -DADH_BUILD_CLIENT=OFF -DADH_BUILD_TESTS=ON ${ADH_CMAKE_ARGS:-} >/dev/null
  cmake --build "$BUILD_DIR" -j"$JOBS" --target fuzzers
fi

export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1:symbolize=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$PWD/tests/fuzz/lsan.supp}  # third-party leaks only, each explained there
mkdir -p "$BUILD_DIR/fuzz/artifacts"
failed=0
printf '%-10s %12s %10s %8s %s\n' target executions exec/s corpus result
for t in $TARGETS; do
  work="$BUILD_DIR/fuzz/corpus-$t"  # what this run learns; the repo's corpus stays the seeds
  log="$BUILD_DIR/fuzz/$t.log"
  mkdir -p "$work"
  set +e
  "$BUILD_DIR/tests/fuzz/fuzz_$t" -max_total_time="$SECONDS_PER_TARGET" -print_final_stats=1 -max_len=8192 \
    -timeout=25 -rss_limit_mb=2048 -artifact_prefix="$BUILD_DIR/fuzz/artifacts/$t-" \
    "$work" "tests/fuzz/corpus/$t" >"$log" 2>&1
  rc=$?
  set -e
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
  size=$(find "$work" -type f | wc -l)
  result=ok
  if [[ $rc -ne 0 ]]; then
    result="FAILED (rc $rc; see $log)"
    failed=1
    grep -E "ERROR|contract violated|SUMMARY|runtime error" "$log" | head -5 >&2 || true
  fi
  printf '%-10s %12s %10s %8s %s\n' "$t" "${execs:-?}" "${rate:-?}" "$size" "$result"
done
exit $failed
