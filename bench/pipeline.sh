#!/usr/bin/env bash
# The whole `./run.sh` job timed: `sphmovie run cases/dam_break.toml` (the run, its figure, movie
# and VTK) N times into a scratch directory, each run's wall time (run.json `wall_s`, the run
# from its first step to its last file), the process's, and the media's stages, then the medians.
# This is the number behind docs/PERFORMANCE.md's "./run.sh job" section; bench/run.sh is the
# solver alone.
# It times the run as users start it, the thread governor on (run.json solver_teams says which
# team sizes stepped); pass --fixed-threads to time all threads pinned instead.
# Timings are noisy on a shared machine: run it on a quiet one.
# Usage: bench/pipeline.sh [BUILD_DIR] [RUNS] [extra `sphmovie run` arguments, e.g. --set output.preset=superfast]
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${1:-build}
RUNS=${2:-5}
shift $(( $# > 1 ? 2 : $# ))
[ -x "$BUILD/app/sphmovie" ] || cmake --build "$BUILD" --target sphmovie -j "$(nproc)"
source scripts/openmp_env.sh
sph_bound_openmp_spinning # as ./run.sh does
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
times=()
for r in $(seq "$RUNS"); do
    t0=$(date +%s.%N)
    "$BUILD/app/sphmovie" run cases/dam_break.toml -o "$out/run" --force --quiet "$@" \
        > /dev/null
    t1=$(date +%s.%N)
    cp "$out/run/run.json" "$out/run$r.json"
    times+=("$t0:$t1")
done
PY=python3
[ -x /usr/bin/python3 ] && PY=/usr/bin/python3
"$PY" - "$out" "$RUNS" "${times[@]}" << 'PYEOF'
import json, statistics, sys
out, runs = sys.argv[1], int(sys.argv[2])
process = [float(t.split(":")[1]) - float(t.split(":")[0]) for t in sys.argv[3:]]
docs = [json.load(open(f"{out}/run{r + 1}.json")) for r in range(runs)]
stages = ["draw", "encode", "snapshot_io", "figure", "solver_waited"]
print(f"# sphmovie run cases/dam_break.toml, {runs} runs, -j {docs[0]['threads']} "
      f"(thread governor {docs[0].get('thread_governor', '?')}), {docs[0]['steps']} steps, "
      f"video {docs[0].get('video_codec', '?')}")
print()
teams = lambda d: " ".join(f"{k}:{v}" for k, v in sorted(d.get("solver_teams", {}).items()))
print("| run | wall_s (s) | process (s) | " + " | ".join(f"{s} (s)" for s in stages) +
      " | steps by team size |")
print("|---|---|---|" + "---|" * len(stages) + "---|")
for r, (d, p) in enumerate(zip(docs, process)):
    m = d.get("media_seconds", {})
    print(f"| {r + 1} | {d['wall_s']:.3f} | {p:.3f} | " +
          " | ".join(f"{m.get(s, 0.0):.3f}" for s in stages) + f" | {teams(d)} |")
med = lambda xs: statistics.median(xs)
print(f"| median | {med([d['wall_s'] for d in docs]):.3f} | {med(process):.3f} | " +
      " | ".join(f"{med([d.get('media_seconds', {}).get(s, 0.0) for d in docs]):.3f}" for s in stages)
      + " | |")
PYEOF
