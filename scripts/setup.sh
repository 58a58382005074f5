#!/usr/bin/env bash
# Installs the Debian packages sphmovie needs (only those missing), then configures and builds
# Release in build/. Used by run.sh and test.sh; safe to run again.
set -euo pipefail
cd "$(dirname "$0")/.."

PACKAGES=(
    build-essential cmake pkg-config
    libeigen3-dev libosmesa6-dev libpng-dev
    libavcodec-dev libavformat-dev libswscale-dev libavutil-dev
    libgtest-dev libgmock-dev libbenchmark-dev
    libtomlplusplus-dev libcli11-dev libfmt-dev nlohmann-json3-dev libssl-dev
    libfreetype-dev libfontconfig-dev fonts-dejavu-core
    python3 python3-numpy python3-pandas python3-matplotlib python3-pytest python3-setuptools python3-venv
    libhdf5-dev python3-h5py
    parallel
)

missing=()
for p in "${PACKAGES[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
    echo "setup: installing missing Debian packages: ${missing[*]}"
    SUDO=""
    if [ "$(id -u)" -ne 0 ]; then
        command -v sudo >/dev/null || { echo "setup: need root or sudo to install ${missing[*]}" >&2; exit 1; }
        SUDO="sudo"
    fi
    $SUDO env DEBIAN_FRONTEND=noninteractive apt-get update -qq
    $SUDO env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

BUILD_DIR=${BUILD_DIR:-build}
cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release ${SPH_CMAKE_ARGS:-} >/dev/null
cmake --build "$BUILD_DIR" -j "$(nproc)" "$@"
