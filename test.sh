#!/usr/bin/env bash
# Installs what is missing, builds everything, and runs every test through ctest.
# Extra arguments go to ctest (e.g. ./test.sh -L unit).
set -euo pipefail
cd "$(dirname "$0")"
scripts/setup.sh
cd build
# ctest runs tests side by side, each with OpenMP threads for every core: bounded spinning at the
# barriers (app/main.cpp, runWithBoundedSpinning) keeps them from waiting on each other.
export GOMP_SPINCOUNT=${GOMP_SPINCOUNT:-5000}
ctest --output-on-failure -j "$(nproc)" "$@"
