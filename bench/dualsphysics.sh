#!/usr/bin/env bash
# sphmovie against DualSPHysics 5.4 (CPU) on the 2D dam break, whole processes timed in
# alternation on one machine (docs/PERFORMANCE.md "Against DualSPHysics").
#   DualSPHysics: bench/dualsphysics/dam_break_2d_Def.xml (no obstacle: tank 1.5 x 0.6 m, a
#     0.5 x 0.5 m column; DBC, Verlet, Wendland, h = 1.3 dp, alpha 0.1, Fourtakas DDT 0.1,
#     CFL 0.2, c0 = 22.147 m/s) made by GenCase at each dp, then
#     DualSPHysics5.4CPU_linux64 CASE OUT -cpu -ompthreads:2 -sv:none -svres:0 -svtimers:0 -svdomainvtk:0
#   sphmovie: sphmovie run cases/dam_break.toml (the default dam break, its triangular obstacle
#     included) to t = 0.6 s at particles.dx = dp, -j 2 --fixed-threads (both codes on all
#     their threads at every step, as DualSPHysics runs), with no movie, VTK, figure, figure
#     panels or checkpoints (its metrics.csv and run.json stay).
# Each pair is one DualSPHysics run, then one sphmovie run; the ratio of a pair is sphmovie's
# wall time over DualSPHysics'. Printed: each time (wall, and CPU of all threads), the ratios and
# their median, the median ratio a step (the codes' step-size rules differ), both codes' particle
# and step counts, and the load average at the start and after each pair, with
# bench/host_probe.sh's line (the machine's state) before the first pair and after each pair.
# Both processes run with the same libgomp wait policy: the GOMP_SPINCOUNT sphmovie sets for
# itself (scripts/openmp_env.sh; docs/PERFORMANCE.md "Threads at barriers"), unless
# GOMP_SPINCOUNT or OMP_WAIT_POLICY is already set.
# DualSPHysics is not part of sphmovie: DSPH_BIN_DIR is a directory holding GenCase_linux64 (the
# v5.0.229 binary) and DualSPHysics5.4CPU_linux64, built by the user from DualSPHysics' sources.
# Usage: bench/dualsphysics.sh DSPH_BIN_DIR [PAIRS=5] [DX... = 0.01 0.005]
#   THREADS=N in the environment: N threads for both instead of 2 (THREADS=1 times the codes'
#   work on one core, which a loaded machine disturbs less than two threads meeting at barriers).
set -euo pipefail

usage() {
    echo "usage: bench/dualsphysics.sh DSPH_BIN_DIR [PAIRS=5] [DX... = 0.01 0.005]" >&2
    exit 2
}
[ $# -ge 1 ] || usage
[ -d "$1" ] || {
    echo "bench/dualsphysics.sh: DSPH_BIN_DIR '$1' is not a directory; give the directory holding" \
        "GenCase_linux64 and DualSPHysics5.4CPU_linux64 (docs/PERFORMANCE.md \"Against DualSPHysics\")" >&2
    exit 2
}
DSPH=$(cd "$1" && pwd)
GENCASE=$DSPH/GenCase_linux64
SOLVER=$DSPH/DualSPHysics5.4CPU_linux64
for bin in "$GENCASE" "$SOLVER"; do
    if [ ! -x "$bin" ]; then
        echo "bench/dualsphysics.sh: $bin is missing or not executable. sphmovie does not ship" \
            "DualSPHysics: build DualSPHysics 5.4's CPU solver and put GenCase_linux64 v5.0.229 beside" \
            "it, as docs/PERFORMANCE.md \"Against DualSPHysics\" describes" >&2
        exit 2
    fi
done
PAIRS=${2:-5}
[[ $PAIRS =~ ^[1-9][0-9]*$ ]] || {
    echo "bench/dualsphysics.sh: PAIRS '$PAIRS' is not a positive whole number" >&2
    exit 2
}
shift $(($# > 1 ? 2 : 1))
DXS=("$@")
[ ${#DXS[@]} -gt 0 ] || DXS=(0.01 0.005)
for dx in "${DXS[@]}"; do
    [[ $dx =~ ^0\.[0-9]*[1-9][0-9]*$ ]] || {
        echo "bench/dualsphysics.sh: DX '$dx' is not a spacing in metres below 1, e.g. 0.01" >&2
        exit 2
    }
done
THREADS=${THREADS:-2}
[[ $THREADS =~ ^[1-9][0-9]*$ ]] || {
    echo "bench/dualsphysics.sh: THREADS '$THREADS' is not a positive whole number" >&2
    exit 2
}

cd "$(dirname "$0")/.."
EXE=build/app/sphmovie
if [ ! -x "$EXE" ]; then
    if [ -f build/build.ninja ]; then
        cmake --build build --target sphmovie -j 2
    else
        scripts/setup.sh --target sphmovie
    fi
fi
DEF=bench/dualsphysics/dam_break_2d_Def.xml
source scripts/openmp_env.sh
sph_bound_openmp_spinning
export LD_LIBRARY_PATH=$DSPH${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# wall SECONDS_FILE LOG COMMAND...: runs COMMAND with its output in LOG, its wall time and its
# CPU time (user + system, all threads) in seconds in SECONDS_FILE; exits naming LOG when COMMAND
# fails.
wall() {
    local out=$1 log=$2 rc=0
    shift 2
    /usr/bin/time -f "%e %U %S" -o "$out" "$@" > "$log" 2>&1 || rc=$?
    if [ $rc -ne 0 ]; then
        echo "bench/dualsphysics.sh: '$*' failed (exit $rc); its output:" >&2
        tail -20 "$log" >&2
        exit 1
    fi
}

echo "# sphmovie $(git rev-parse --short HEAD 2>/dev/null || echo '?') against DualSPHysics in $DSPH," \
    "$(date -u '+%Y-%m-%d %H:%M UTC'), $PAIRS pairs a dx, $THREADS threads, GOMP_SPINCOUNT=${GOMP_SPINCOUNT:-unset}" \
    "OMP_WAIT_POLICY=${OMP_WAIT_POLICY:-unset}, load average $(cut -d' ' -f1-3 /proc/loadavg)"
bench/host_probe.sh build
for dx in "${DXS[@]}"; do
    dir=$work/dx$dx
    mkdir -p "$dir"
    # The case at this dp: the Dp variable's value replaced (this GenCase has no option for it).
    sed "s|<newvarcte Dp=\"0.01\"|<newvarcte Dp=\"$dx\"|" "$DEF" > "$dir/case_Def.xml"
    grep -q "<newvarcte Dp=\"$dx\"" "$dir/case_Def.xml" || {
        echo "bench/dualsphysics.sh: $DEF has no '<newvarcte Dp=\"0.01\"' to set dp in" >&2
        exit 1
    }
    wall "$dir/gencase.s" "$dir/gencase.log" "$GENCASE" "$dir/case_Def" "$dir/case" -save:-all,+bi
    # The expected counts: the column's (0.5/dp)^2; the floor's 1.5/dp + 2 and 0.6/dp on each wall.
    read -r want_b want_f < <(awk -v d="$dx" 'BEGIN {
        printf "%d %d\n", int(1.5 / d + 0.5) + 2 + 2 * int(0.6 / d + 0.5), int(0.5 / d + 0.5) ^ 2 }')
    read -r got_b got_f < <(sed -nE 's/^Total particles: [0-9]+ \(bound=([0-9]+) .*fluid=([0-9]+)\).*/\1 \2/p' \
        "$dir/gencase.log")
    if [ "${got_b:-}" != "$want_b" ] || [ "${got_f:-}" != "$want_f" ]; then
        echo "bench/dualsphysics.sh: GenCase made ${got_b:-?} boundary + ${got_f:-?} fluid particles" \
            "at dp = $dx, not $want_b + $want_f; its log ends:" >&2
        tail -30 "$dir/gencase.log" >&2
        exit 1
    fi

    sph_args=(run cases/dam_break.toml --set time.end=0.6 --set particles.dx="$dx"
        --set output.movie=false --set output.vtk=false --set output.figure=false
        --set 'output.times=[]' --set output.checkpoint_interval=0 -j "$THREADS" --fixed-threads -q
        -o "$dir/sph")
    dsph_s=() sph_s=() dsph_cpu=() sph_cpu=()
    for p in $(seq "$PAIRS"); do
        rm -rf "$dir/dsph_out" "$dir/sph"
        wall "$dir/t" "$dir/dsph.log" "$SOLVER" "$dir/case" "$dir/dsph_out" -cpu -ompthreads:"$THREADS" \
            -sv:none -svres:0 -svtimers:0 -svdomainvtk:0
        read -r w u s < "$dir/t"
        dsph_s+=("$w") dsph_cpu+=("$(awk "BEGIN{print $u + $s}")")
        wall "$dir/t" "$dir/sph.log" "$EXE" "${sph_args[@]}"
        read -r w u s < "$dir/t"
        sph_s+=("$w") sph_cpu+=("$(awk "BEGIN{print $u + $s}")")
        echo "dx = $dx pair $p: DualSPHysics ${dsph_s[-1]} s (CPU ${dsph_cpu[-1]} s), sphmovie" \
            "${sph_s[-1]} s (CPU ${sph_cpu[-1]} s), load average $(cut -d' ' -f1-3 /proc/loadavg)"
        bench/host_probe.sh build
    done
    # The summary at the end of DualSPHysics' log (Run.out).
    dsph_steps=$(sed -nE 's/^Steps of simulation\.*: *([0-9,]+).*/\1/p' "$dir/dsph.log" | tail -1)
    dsph_out=$(sed -nE 's/^Excluded particles\.*: *([0-9,]+).*/\1/p' "$dir/dsph.log" | tail -1)
    dsph_steps=${dsph_steps//,/} dsph_out=${dsph_out//,/}
    python3 - "$dx" "$got_b" "$got_f" "${dsph_steps:-?}" "${dsph_out:-?}" "$dir/sph/run.json" \
        "${dsph_s[*]}" "${sph_s[*]}" "${dsph_cpu[*]}" "${sph_cpu[*]}" << 'EOF'
import json, statistics, sys
dx, nb, nf, dsteps, dout, run_json = sys.argv[1:7]
run = json.load(open(run_json))
dsph, sph, dsph_cpu, sph_cpu = ([float(t) for t in a.split()] for a in sys.argv[7:11])
ratios = [s / d for s, d in zip(sph, dsph)]
print(f"dx = {dx}: DualSPHysics {nb} boundary + {nf} fluid, {dsteps} steps, {dout} particles out;"
      f" sphmovie {run['n_boundary']} boundary + {run['n_fluid']} fluid, {run['steps']} steps,"
      f" {run['fluid_lost']} lost")
print(f"  DualSPHysics (s): {' '.join(f'{t:.2f}' for t in dsph)}   median {statistics.median(dsph):.2f}")
print(f"  sphmovie (s):     {' '.join(f'{t:.2f}' for t in sph)}   median {statistics.median(sph):.2f}")
print(f"  sphmovie / DualSPHysics: {' '.join(f'{r:.3f}' for r in ratios)}"
      f"   median {statistics.median(ratios):.3f}")
if dsteps.isdigit():
    per_step = statistics.median(s / run["steps"] / (d / int(dsteps)) for s, d in zip(sph, dsph))
    print(f"  the same a step (sphmovie {run['steps']} steps, DualSPHysics {dsteps}): median {per_step:.3f}")
print(f"  CPU time (s), DualSPHysics: {' '.join(f'{t:.2f}' for t in dsph_cpu)};"
      f" sphmovie: {' '.join(f'{t:.2f}' for t in sph_cpu)}")
EOF
done
