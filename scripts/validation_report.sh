#!/usr/bin/env bash
# Regenerates the measurements behind docs/VALIDATION.md: the runs and sweeps below, their
# sweep.md tables (printed) and their plots, copied into docs/figures/validation/. About 15
# minutes on a 2-core machine; needs a Release build in build/ (scripts/setup.sh).
# Usage: scripts/validation_report.sh [OUT_DIR]   (default out/validation)
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=${1:-out/validation}
FIG=docs/figures/validation
mkdir -p "$OUT" "$FIG"
S=build/app/sphmovie

# Single runs at the paper's resolution, plotted against their references.
for c in dam_break bore; do
    $S run "cases/$c.toml" -o "$OUT/$c" -q --set output.movie=false --set output.vtk=false
    $S plot "$OUT/$c" -o "$FIG/${c}_vs_reference.png" > /dev/null
done

sweep() { # name case args...
    local name=$1 case=$2
    shift 2
    $S sweep "cases/$case.toml" "$@" -o "$OUT/$name" -q
    cp "$OUT/$name/sweep.png" "$FIG/$name.png"
    echo "### $name"
    echo
    echo '```sh'
    echo "sphmovie sweep cases/$case.toml $*"
    echo '```'
    tail -n +3 "$OUT/$name/sweep.md"
    echo
}
# The quality presets, one run at a time on 2 threads so that wall times compare.
sweep quality_dam_break dam_break --vary quality=draft,paper,fine --jobs 1 -j 2
sweep quality_bore bore --vary quality=draft,paper,fine --jobs 1 -j 2
# Resolution, to t = 0.4 s (before the surge reaches the far wall), with self-convergence.
sweep dx_dam_break dam_break --vary particles.dx=0.04,0.02,0.01,0.005 --set time.end=0.4 \
    --jobs 1 -j 2
# Integrator and boundary force at the paper's resolution.
sweep model_dam_break dam_break --vary time.integrator=leapfrog,predictor_corrector \
    --vary physics.boundary=tang_mao,lennard_jones --jobs 1 -j 2
# Stability: CFL alone (force criteria off), sound speed, boundary-force strength and exponent.
sweep cfl_dam_break dam_break --vary time.cfl=0.05,0.1,0.2,0.3,0.4,0.5,0.6,0.8,1.2 \
    --set particles.dx=0.02 --set time.relax=0.1 --set time.end=0.4 --set time.force_factor=2
sweep c0_dam_break dam_break --vary physics.c0_factor=3,4,5,10,20,30,100 \
    --set particles.dx=0.02 --set time.relax=0.1 --set time.end=0.4
sweep boundary_force_dam_break dam_break --vary physics.A=0.6,6,60,600,6000,60000 \
    --vary physics.n=1,4,12 --set particles.dx=0.02 --set time.relax=0.1 --set time.end=0.4
