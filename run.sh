#!/usr/bin/env bash
# Quick start: installs what is missing, builds, and runs the dam-break case into out/dam_break/.
# Extra arguments go to `sphmovie run` (e.g. ./run.sh --set physics.alpha=0.05).
set -euo pipefail
cd "$(dirname "$0")"
scripts/setup.sh --target sphmovie # the program only; ./test.sh builds the rest
# The spin bound sphmovie otherwise sets for itself by re-executing once (docs/PERFORMANCE.md,
# "Threads at barriers"): set here, the 150 shared libraries are loaded once, not twice (about 40 ms).
source scripts/openmp_env.sh
sph_bound_openmp_spinning
build/app/sphmovie run cases/dam_break.toml -o out/dam_break "$@"
