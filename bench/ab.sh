#!/usr/bin/env bash
# Two builds of sphmovie on the whole default dam break, interleaved: OLD, NEW, OLD, NEW, ...
# PAIRS times, each run `sphmovie run cases/dam_break.toml` at particles.dx = DX with no
# relaxation, no media, no checkpoints and `-j THREADS` (the thread governor on, as users run
# it; pass --fixed-threads after THREADS to pin the team). Prints each run's wall seconds, steps
# and the steps by team size from its run.json, each pair's ratio OLD / NEW and the load
# average, then the medians. On a shared or noisy machine only the pairwise ratios compare.
# bench/host_probe.sh's line (the machine's state, from build/) comes before the first pair and
# after each pair, so that each pair's state can be read beside it.
# Usage: bench/ab.sh OLD_SPHMOVIE NEW_SPHMOVIE [PAIRS=5] [DX=0.005] [THREADS=2] [extra run args]
set -euo pipefail
cd "$(dirname "$0")/.."
if [ $# -lt 2 ]; then
    sed -n '2,10p' "$0" | sed 's/^# \{0,1\}//' >&2
    exit 2
fi
OLD=$1 NEW=$2 PAIRS=${3:-5} DX=${4:-0.005} THREADS=${5:-2}
shift $(($# < 5 ? $# : 5))
for exe in "$OLD" "$NEW"; do
    if [ ! -x "$exe" ]; then
        echo "bench/ab.sh: $exe is not an executable sphmovie; give the paths of two builds'" \
            "app/sphmovie" >&2
        exit 2
    fi
done
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
args=(run cases/dam_break.toml --set particles.dx="$DX" --set time.relax=0
    --set output.movie=false --set output.figure=false --set output.vtk=false
    --set 'output.times=[]' --set output.checkpoint_interval=0 -j "$THREADS" -q "$@")
echo "# bench/ab.sh: dam break dx = $DX, -j $THREADS $*, $PAIRS pairs, $(date -u +%FT%TZ)"
bench/host_probe.sh build
walls_old=() walls_new=()
for p in $(seq "$PAIRS"); do
    for side in old new; do
        exe=$OLD
        [ "$side" = new ] && exe=$NEW
        rm -rf "$out/$side"
        "$exe" "${args[@]}" -o "$out/$side" > "$out/$side.log" 2>&1 || {
            echo "bench/ab.sh: the $side build failed; its output:" >&2
            cat "$out/$side.log" >&2
            exit 1
        }
        w=$(python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['wall_s'])" \
            "$out/$side/run.json")
        python3 -c "
import json, sys
d = json.load(open(sys.argv[1]))
teams = ' '.join(f'{k}:{v}' for k, v in sorted(d.get('solver_teams', {}).items()))
print(f'pair {sys.argv[2]} {sys.argv[3]}: {d[\"wall_s\"]:.3f} s, {d[\"steps\"]} steps,'
      f' steps by team size {teams}')" "$out/$side/run.json" "$p" "$side"
        if [ "$side" = old ]; then walls_old+=("$w"); else walls_new+=("$w"); fi
    done
    echo "pair $p: ratio old / new $(python3 -c "print(f'{${walls_old[-1]} / $w:.3f}')")," \
        "load average $(cut -d' ' -f1-3 /proc/loadavg)"
    bench/host_probe.sh build
done
python3 - "${walls_old[*]}" "${walls_new[*]}" <<'EOF'
import statistics, sys
old = [float(v) for v in sys.argv[1].split()]
new = [float(v) for v in sys.argv[2].split()]
ratios = [a / b for a, b in zip(old, new)]
print(f"old (s): {' '.join(f'{v:.3f}' for v in old)}   median {statistics.median(old):.3f}")
print(f"new (s): {' '.join(f'{v:.3f}' for v in new)}   median {statistics.median(new):.3f}")
print(f"old / new: {' '.join(f'{r:.2f}' for r in ratios)}   median {statistics.median(ratios):.2f}")
EOF
