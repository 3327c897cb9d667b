#!/usr/bin/env bash
# The test command of the README: configure, build (Release, -j2) and run every ctest test.
# Benchmarks are built but not run. Assumes deploy/install-deps.sh has been run once.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=${BUILD_DIR:-build}
JOBS=${JOBS:-2}

cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=Release -DADH_SKIP_MODULES= \
  -DADH_BUILD_SERVER=ON -DADH_BUILD_CLIENT=ON -DADH_BUILD_TESTS=ON
cmake --build "$BUILD_DIR" -j"$JOBS"
ctest --test-dir "$BUILD_DIR" --output-on-failure -j"$JOBS"
