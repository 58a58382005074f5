#!/usr/bin/env bash
# Installs what is missing, builds everything, and runs every test through ctest.
# Extra arguments go to ctest (e.g. ./test.sh -L unit).
set -euo pipefail
cd "$(dirname "$0")"
scripts/setup.sh
cd build
ctest --output-on-failure -j "$(nproc)" "$@"
