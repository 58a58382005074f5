#!/usr/bin/env bash
# Cost and error side by side: runs the dam break at several values of one case key and reports,
# for each, the wall time, steps, and the surge-front error against Martin & Moyce (1952) up to
# the obstacle (T <= 1.0). Usage:
#   bench/accuracy_vs_cost.sh particles.dx 0.02 0.01 0.005
#   bench/accuracy_vs_cost.sh time.integrator leapfrog predictor_corrector
# Needs a Release build in build/ (./run.sh or scripts/setup.sh makes one).
set -euo pipefail
cd "$(dirname "$0")/.."
key=$1; shift
out=${OUT:-out/accuracy_vs_cost}
mkdir -p "$out"
printf "%-28s %8s %8s %10s %10s\n" "$key" "wall_s" "steps" "front_err" "front_max"
for v in "$@"; do
    dir="$out/${key//./_}_$v"
    build/app/sphmovie run cases/dam_break.toml -o "$dir" -q --set "$key=$v" \
        --set time.end=0.25 --set "output.times=[]" --set output.movie=false --set output.vtk=false
    python3 - "$dir" "$key=$v" <<'PY'
import csv, json, math, sys
d, label = sys.argv[1], sys.argv[2]
run = json.load(open(d + "/run.json"))
rows = list(csv.DictReader(open(d + "/metrics.csv")))
ref = [tuple(map(float, l.split(","))) for l in open("tests/data/martin_moyce_1952_square_front.csv")
       if l[0].isdigit()]
a, g = 0.5, 9.81
ts = [float(r["t"]) for r in rows]; zs = [float(r["front_x"]) / a for r in rows]
errs = []
for T, Z in ref:
    t = T * math.sqrt(a / g)
    if T > 1.0 or t > ts[-1]:
        break
    k = next(i for i in range(1, len(ts)) if ts[i] >= t)
    w = (t - ts[k-1]) / (ts[k] - ts[k-1])
    errs.append((1 - w) * zs[k-1] + w * zs[k] - Z)
rms = math.sqrt(sum(e * e for e in errs) / len(errs))
print(f"{label.split('=',1)[1]:<28} {run['wall_s']:8.1f} {run['steps']:8d} {rms:10.3f} {max(map(abs, errs)):10.3f}")
PY
done
