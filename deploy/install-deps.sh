#!/usr/bin/env bash
# Installs the Debian and npm packages adhpack needs. Idempotent: apt-get skips what is already
# installed. Run as root (or with sudo).
#   bash deploy/install-deps.sh           # everything the tests and CI need (the default)
#   bash deploy/install-deps.sh --demo    # only what the quickstart's demo needs: the build
#                                         # packages and the dashboard's npm packages (no browser,
#                                         # clang, Slurm or munge; minutes less on a fresh machine)
set -euo pipefail
WHAT=${1:-all}
case "$WHAT" in all|--all) WHAT=all ;; --demo) WHAT=demo ;; *) echo "usage: $0 [--demo]" >&2; exit 2 ;; esac

BUILD_PACKAGES=(
  build-essential cmake ninja-build pkg-config git
  libboost-dev            # Asio + Beast (header-only, 1.74)
  nlohmann-json3-dev      # JSON
  libvalijson-dev         # JSON Schema validation
  libeigen3-dev           # small vector algebra
  libsqlite3-dev          # result ledger
  libhdf5-dev             # H5MD snapshots
  voro++-dev              # Voronoi cells
  libcli11-dev            # command-line parsing
  libspdlog-dev           # logging
  libssl-dev              # TLS (https), SHA-256 of job specs and of tokens, random tokens
  libgtest-dev libgmock-dev libbenchmark-dev
)
TEST_PACKAGES=(
  curl hdf5-tools python3
  chromium                # the dashboard's browser test (tests/server/dashboard), headless
  openssl                 # the TLS tests make their own CA and certificate with it
  clang-14 libfuzzer-14-dev libclang-rt-14-dev  # .ci/run: the ASan + UBSan tree and the fuzzers (tests/fuzz)
  slurm-wlm munge         # the Slurm executor's test runs a single-node cluster (tests/support/slurm_cluster.sh)
)
# Optional: the side-by-side LAMMPS benchmark and the HTTP load benchmark.
BENCH_PACKAGES=(lammps wrk)

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi

export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q
if [ "$WHAT" = demo ]; then
  $SUDO apt-get install -y -q --no-install-recommends "${BUILD_PACKAGES[@]}"
else
  $SUDO apt-get install -y -q --no-install-recommends "${BUILD_PACKAGES[@]}" "${TEST_PACKAGES[@]}"
fi
if [ "${ADH_WITH_BENCH_DEPS:-0}" = "1" ]; then
  $SUDO apt-get install -y -q --no-install-recommends "${BENCH_PACKAGES[@]}"
fi

# The dashboard's npm packages (three.js, Plotly, esbuild; puppeteer-core for its browser test),
# exactly as server/dashboard/package-lock.json pins them. Node comes from Debian where the
# machine has none.
if ! command -v npm >/dev/null; then
  $SUDO apt-get install -y -q --no-install-recommends nodejs npm
fi
(cd "$(dirname "$0")/../server/dashboard" && PUPPETEER_SKIP_DOWNLOAD=1 npm ci --no-audit --no-fund)
# The API contract's tests (tests/api: Redocly CLI lints schemas/openapi.json; openapi-typescript and
# openapi-fetch make a client of it), as tests/api/package-lock.json pins them. None of them needs
# an install script (the one there, core-js's, only prints a banner), so none is run.
if [ "$WHAT" = all ]; then
  (cd "$(dirname "$0")/../tests/api" && npm ci --no-audit --no-fund --ignore-scripts)
fi
