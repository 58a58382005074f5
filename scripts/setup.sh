#!/usr/bin/env bash
# Installs the Debian packages sphmovie needs (only those missing), then configures and builds
# Release in build/. Used by run.sh and test.sh; safe to run again.
set -euo pipefail
cd "$(dirname "$0")/.."

PACKAGES=(
    build-essential cmake ninja-build pkg-config
    libeigen3-dev libpng-dev
    libegl-dev libgl-dev libegl-mesa0 libgl1-mesa-dri
    libavcodec-dev libavformat-dev libavutil-dev libyuv-dev libdeflate-dev
    libgtest-dev libgmock-dev libbenchmark-dev
    libtomlplusplus-dev libcli11-dev libfmt-dev nlohmann-json3-dev libssl-dev
    libfreetype-dev libfontconfig-dev fonts-dejavu-core libcairo2-dev
    poppler-utils librsvg2-bin
    python3 python3-numpy python3-pandas python3-matplotlib python3-pytest python3-setuptools python3-venv
    libhdf5-dev python3-h5py
    parallel
)

# Installed where the distribution has them: OSMesa left Mesa in 25.1, and without it sphmovie
# draws with EGL alone (the build needs one of the two render backends).
OPTIONAL=(libosmesa6-dev)

# One dpkg-query for all of them (one call per package took 0.3 s of every ./run.sh).
have=" $(dpkg-query -W -f='${Package}:${Status}\n' "${PACKAGES[@]}" "${OPTIONAL[@]}" 2>/dev/null |
    sed -n 's/^\([^:]*\):.*install ok installed$/\1/p' | tr '\n' ' ' || true) "
missing=()
for p in "${PACKAGES[@]}"; do
    [[ $have == *" $p "* ]] || missing+=("$p")
done
optional=()
for p in "${OPTIONAL[@]}"; do
    [[ $have == *" $p "* ]] || optional+=("$p")
done
if [ ${#missing[@]} -gt 0 ] || [ ${#optional[@]} -gt 0 ]; then
    SUDO=""
    if [ "$(id -u)" -ne 0 ]; then
        command -v sudo >/dev/null || { echo "setup: need root or sudo to install ${missing[*]} ${optional[*]}" >&2; exit 1; }
        SUDO="sudo"
    fi
    $SUDO env DEBIAN_FRONTEND=noninteractive apt-get update -qq
    for p in "${optional[@]}"; do
        if apt-cache policy "$p" 2>/dev/null | grep -q 'Candidate: [^(]'; then
            missing+=("$p")
        else
            echo "setup: $p is not in this distribution; building without it"
        fi
    done
fi
if [ ${#missing[@]} -gt 0 ]; then
    echo "setup: installing missing Debian packages: ${missing[*]}"
    $SUDO env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

BUILD_DIR=${BUILD_DIR:-build}
# Configured once (or again with SPH_CMAKE_ARGS); after that the build reconfigures by itself
# when a CMakeLists.txt changes (a configure each time took 0.6 s of every ./run.sh).
# A new build directory is configured for Ninja: its check of an up-to-date build takes 0.01 s
# where make's took 0.17 s of every ./run.sh, and it builds the whole tree as one graph. (A
# directory configured before keeps its generator: cmake refuses to change it.)
if [ ! -f "$BUILD_DIR/CMakeCache.txt" ]; then
    cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=Release ${SPH_CMAKE_ARGS:-} >/dev/null
elif [ -n "${SPH_CMAKE_ARGS:-}" ]; then
    cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release ${SPH_CMAKE_ARGS:-} >/dev/null
fi
# A Ninja directory is built by ninja itself: `cmake --build` only starts it, 14 ms of every
# ./run.sh. Arguments of the form `--target NAME` (what run.sh passes) become ninja's NAME; any
# other form goes to `cmake --build` as before.
if [ -f "$BUILD_DIR/build.ninja" ] && command -v ninja > /dev/null; then
    args=("$@")
    targets=()
    while [ $# -ge 2 ] && [ "$1" = --target ]; do
        targets+=("$2")
        shift 2
    done
    if [ $# = 0 ]; then
        cd "$BUILD_DIR" && exec ninja -j "$(nproc)" "${targets[@]}"
    fi
    set -- "${args[@]}"
fi
cmake --build "$BUILD_DIR" -j "$(nproc)" "$@"
