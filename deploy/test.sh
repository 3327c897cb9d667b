#!/usr/bin/env bash
# The test command of the README: configure, build (Release, -j2) and run every ctest test.
# Benchmarks are built but not run. Assumes deploy/install-deps.sh has been run once.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=${BUILD_DIR:-build}
JOBS=${JOBS:-2}

# ADH_CMAKE_ARGS: extra configure options (.ci/run passes -DADH_WARNINGS_AS_ERRORS=ON).
# shellcheck disable=SC2086  # the options are words on purpose
cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=Release -DADH_SKIP_MODULES= \
  -DADH_BUILD_SERVER=ON -DADH_BUILD_CLIENT=ON -DADH_BUILD_TESTS=ON ${ADH_CMAKE_ARGS:-}
cmake --build "$BUILD_DIR" -j"$JOBS"
# Every test carries a label: the sanitizer run of .ci/run selects its tests by label (tests/CMakeLists.txt).
unlabelled=$(ctest --test-dir "$BUILD_DIR" -N -LE . | grep -c 'Test *#' || true)
if [ "$unlabelled" -ne 0 ]; then
  ctest --test-dir "$BUILD_DIR" -N -LE . >&2
  echo "deploy/test.sh: $unlabelled test(s) without a label: give each a LABELS entry" >&2
  exit 1
fi
# A fast gate first (unit, EOS and server tests, about two minutes): a broken basic fails here,
# before the physics, client, browser and Slurm tests start. Together the three lanes run every test once.
ctest --test-dir "$BUILD_DIR" --output-on-failure -j"$JOBS" -L '^(unit|eos|server)$' -LE '^(browser|slurm)$'
ctest --test-dir "$BUILD_DIR" --output-on-failure -j"$JOBS" -LE '^(unit|eos|server)$'
ctest --test-dir "$BUILD_DIR" --output-on-failure -j"$JOBS" -L '^(browser|slurm)$'
