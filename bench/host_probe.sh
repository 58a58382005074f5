#!/usr/bin/env bash
# Prints host_probe's line: the machine's state beside a benchmark's timings (compute on 1 and 2
# threads, triad bandwidth in L2, L3 and DRAM, an OpenMP region's cost; bench/host_probe.cpp,
# docs/PERFORMANCE.md "How to measure"). Builds it in BUILD_DIR first when it is missing, as the
# bench scripts build what they need. The other bench scripts call it; it also runs alone.
# Usage: bench/host_probe.sh [BUILD_DIR=build] [host_probe arguments, e.g. --json]
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${1:-build}
shift $(($# > 0 ? 1 : 0))
exe=$BUILD/bench/host_probe
if [ ! -x "$exe" ]; then
    log=$(mktemp)
    trap 'rm -f "$log"' EXIT
    if [ -f "$BUILD/CMakeCache.txt" ]; then
        build=(cmake --build "$BUILD" --target host_probe -j 2)
    else
        build=(env BUILD_DIR="$BUILD" scripts/setup.sh --target host_probe)
    fi
    if ! "${build[@]}" > "$log" 2>&1; then
        echo "bench/host_probe.sh: building host_probe in $BUILD failed ('${build[*]}'); its output" \
            "ends below. A build configured with -DSPH_BUILD_BENCH=OFF has no host_probe:" \
            "configure $BUILD with -DSPH_BUILD_BENCH=ON" >&2
        tail -20 "$log" >&2
        exit 1
    fi
fi
exec "$exe" "$@"
