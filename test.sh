#!/usr/bin/env bash
# Installs what is missing, builds everything, and runs every test through ctest.
# Extra arguments go to ctest (e.g. ./test.sh -L unit).
set -euo pipefail
cd "$(dirname "$0")"
scripts/setup.sh
# ctest runs tests side by side, each with OpenMP threads for every core: bounded spinning at the
# barriers (scripts/openmp_env.sh, the rule sphmovie follows) keeps them from waiting on each other.
source scripts/openmp_env.sh
sph_bound_openmp_spinning
cd build
ctest --output-on-failure -j "$(nproc)" "$@"
