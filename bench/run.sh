#!/usr/bin/env bash
# Solver throughput on this machine, the real run first:
#   1. BM_RealRun: the default dam break from its state at t = 0.3 s (the surge over the obstacle,
#      both walls loaded), 200 steps at dx = 0.01, 0.005 and 0.0025 m on 1 and 2 threads, with
#      each phase's share and the list builds per step; then the same flow at scale
#      (BM_RealRunRefined: the state at dx = 0.0025 carried onto the lattices of 170 k and 1 M
#      particles, each in a process of its own so that its peak memory is its own) and a moving
#      wall's real run (BM_RealRunWavemaker: the piston wave-maker from t = 2 s), and the growth of
#      the cost per particle-step from 12 k (dx = 0.005) to 1 M particles on each thread count;
#   2. the whole default dam break at dx = 0.005 m as `sphmovie run` runs it (figure, movie, VTK,
#      the thread governor on): the solver's throughput, the wall time and the steps each team
#      size took, from its run.json;
#   3. the cold start (BM_DamBreak): the first 40 steps after the release at dx = 0.02 ... 0.00125 m
#      and about 1 M particles, with the memory per particle, resident at the end and the
#      process's peak (meaningful where the particles dominate the process: the 1 M-particle
#      point, which runs in a process of its own so that its peak is its own); then the neighbour
#      list's build alone (BM_NeighbourBuild) and one rate evaluation's phases alone on the moving
#      flow (BM_RatePhases).
# The whole `./run.sh` job, media included, is bench/pipeline.sh. Timings are noisy on a shared
# machine: run it on a quiet one; --benchmark_repetitions=N (passed through) reports medians.
# The first line printed is bench/host_probe.sh's, the machine's state as the benchmarks start.
# Usage: bench/run.sh [BUILD_DIR] [extra bench_solver arguments]
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${1:-build}
shift $(( $# > 0 ? 1 : 0 ))
[ -x "$BUILD/bench/bench_solver" ] || cmake --build "$BUILD" --target bench_solver -j "$(nproc)"
[ -x "$BUILD/app/sphmovie" ] || cmake --build "$BUILD" --target sphmovie -j "$(nproc)"
bench/host_probe.sh "$BUILD"
json=$(mktemp)
big=$(mktemp)
real=$(mktemp)
scale2=$(mktemp)
scale5=$(mktemp)
wave=$(mktemp)
whole=$(mktemp -d)
trap 'rm -rf "$json" "$big" "$real" "$scale2" "$scale5" "$wave" "$whole"' EXIT
"$BUILD/bench/bench_solver" --benchmark_filter='BM_RealRun/' --benchmark_format=json \
    --benchmark_out="$real" --benchmark_out_format=json "$@" > /dev/null
"$BUILD/bench/bench_solver" --benchmark_filter='BM_RealRunRefined/k:2/.*sorted:0' --benchmark_format=json \
    --benchmark_out="$scale2" --benchmark_out_format=json "$@" > /dev/null
nice "$BUILD/bench/bench_solver" --benchmark_filter='BM_RealRunRefined/k:5/.*sorted:0' --benchmark_format=json \
    --benchmark_out="$scale5" --benchmark_out_format=json "$@" > /dev/null
"$BUILD/bench/bench_solver" --benchmark_filter='BM_RealRunWavemaker' --benchmark_format=json \
    --benchmark_out="$wave" --benchmark_out_format=json "$@" > /dev/null
"$BUILD/app/sphmovie" run cases/dam_break.toml --set particles.dx=0.005 -q -o "$whole/run"
"$BUILD/bench/bench_solver" --benchmark_filter='BM_DamBreak/dx_um:500/' --benchmark_format=json \
    --benchmark_out="$big" --benchmark_out_format=json "$@" > /dev/null
"$BUILD/bench/bench_solver" --benchmark_filter='BM_DamBreak/dx_um:[^5]|BM_DamBreak/dx_um:5000|BM_NeighbourBuild|BM_RatePhases' \
    --benchmark_format=json --benchmark_out="$json" --benchmark_out_format=json "$@" > /dev/null
PY=python3
[ -x /usr/bin/python3 ] && PY=/usr/bin/python3
"$PY" - "$json" "$big" "$real" "$whole/run/run.json" "$scale2" "$scale5" "$wave" << 'PYEOF'
import json, sys
doc = json.load(open(sys.argv[1]))
big = json.load(open(sys.argv[2]))["benchmarks"]
real = json.load(open(sys.argv[3]))
run = json.load(open(sys.argv[4]))
scale = [b for f in sys.argv[5:7] for b in json.load(open(f))["benchmarks"]]
wave = json.load(open(sys.argv[7]))

def shown(benchmarks):
    """A point's median where repetitions gave one, else its single run."""
    med = {b["run_name"] for b in benchmarks if b.get("aggregate_name") == "median"}
    return [b for b in benchmarks
            if (b.get("run_type") == "iteration" and b["run_name"] not in med)
            or b.get("aggregate_name") == "median"]

def args(b):
    return dict(p.split(":") for p in b["run_name"].split("/")[1:] if ":" in p)

rctx = real["context"]
print(f"# The real run (BM_RealRun): the default dam break from t = 0.3 s, 200 steps, {rctx['date']},"
      f" load average {' '.join(f'{x:.2f}' for x in rctx.get('load_avg', []))}")
print()
print("| dx (m) | threads | particles | ms/step | M particle-steps/s | builds/step | fluid pairs | pressure | boundary | neighbours | integrate | guards |")
print("|---|---|---|---|---|---|---|---|---|---|---|---|")
for b in shown(real["benchmarks"]):
    a = args(b)
    print(f"| {int(a['dx_um']) * 1e-6:g} | {a['threads']} | {b['particles']:.0f} | {b['real_time']:.3g} | "
          f"{b['particle_steps/s'] / 1e6:.2f} | {b['builds/step']:.2f} | {b['share_fluid_forces']:.0%} | "
          f"{b['share_pressure']:.0%} | {b['share_boundary_force']:.0%} | {b['share_neighbours']:.0%} | "
          f"{b['share_integrate']:.0%} | {b['share_guards']:.0%} |")
print()
print("The real run at scale and per particle: BM_RealRun's rows, then BM_RealRunRefined (the state at"
      " dx = 0.0025 and t = 0.3 s carried onto the finer lattice, 20 steps settled, 200 steps timed,"
      " 100 at 1 M; each size in a process of its own: the peak is its own), then the moving wall's"
      " BM_RealRunWavemaker (the wave-maker from t = 2 s, 200 steps)")
print()
print("| run | dx (m) | threads | particles | ms/step | ns/particle-step | CPU ns/particle-step | builds/step | fluid pairs | neighbours | peak RSS (B/particle) |")
print("|---|---|---|---|---|---|---|---|---|---|---|")
for name, rows in (("dam break", shown(real["benchmarks"])), ("dam break, refined", shown(scale)),
                   ("wave-maker", shown(wave["benchmarks"]))):
    for b in rows:
        a = args(b)
        dx = int(a["dx_um"]) * 1e-6 if "dx_um" in a else 0.0025 / int(a["k"])
        peak = f"{b['peak_B/particle']:.0f}" if "peak_B/particle" in b else ""
        print(f"| {name} | {dx:g} | {a['threads']} | {b['particles']:.0f} | {b['real_time']:.3g} | "
              f"{b['real_time'] * 1e6 / b['particles']:.0f} | {b['cpu_time'] * 1e6 / b['particles']:.0f} | "
              f"{b['builds/step']:.3g} | {b['share_fluid_forces']:.0%} | {b['share_neighbours']:.0%} | {peak} |")
print()
# The scale target (docs/PERFORMANCE.md, "The real run at scale"): the cost per particle-step at 1 M
# against 12 k (dx = 0.005) grows by at most 10 %, for each thread count both points ran on.
small = {args(b)["threads"]: b for b in shown(real["benchmarks"]) if args(b).get("dx_um") == "5000"}
large = {args(b)["threads"]: b for b in shown(scale) if args(b).get("k") == "5"}
for threads in sorted(set(small) & set(large), key=int):
    ns_small = small[threads]["real_time"] * 1e6 / small[threads]["particles"]
    ns_large = large[threads]["real_time"] * 1e6 / large[threads]["particles"]
    print(f"Scale on {threads} thread{'s' if threads != '1' else ''}: {ns_small:.1f} ns a particle-step at "
          f"{small[threads]['particles']:.0f} particles, {ns_large:.1f} at {large[threads]['particles']:.0f}: "
          f"{100 * (ns_large / ns_small - 1):+.1f} % (the target: at most +10 %; one run each, "
          f"so compare interleaved rounds before quoting it)")
print()
n = run["n_fluid"] + run["n_boundary"]
solver = sum(run["solver_seconds"].values())
print(f"The whole default dam break at dx = 0.005 m (sphmovie run, figure, movie and VTK, "
      f"{run['threads']} threads): {n} particles, {run['steps']} steps, solver {solver:.2f} s "
      f"({n * run['steps'] / solver / 1e6:.2f} M particle-steps/s), wall time {run['wall_s']:.2f} s, "
      f"steps by team size " + ", ".join(f"{k}: {v}" for k, v in sorted(run.get("solver_teams", {}).items())))
print()
doc["benchmarks"] = [b for b in doc["benchmarks"] if "BM_DamBreak" in b["run_name"]] + big + \
    [b for b in doc["benchmarks"] if "BM_DamBreak" not in b["run_name"]]
ctx = doc["context"]
# With --benchmark_repetitions=N the JSON holds every repetition and then the aggregates: a
# point that has a median is printed as its median alone (the table says so), one without as
# its single run.
medians = {b["run_name"] for b in doc["benchmarks"] if b.get("aggregate_name") == "median"}
repeats = max((b.get("repetitions", 1) for b in doc["benchmarks"]), default=1)
rows = [b for b in doc["benchmarks"]
        if (b.get("run_type") == "iteration" and b["run_name"] not in medians)
        or b.get("aggregate_name") == "median"]
note = f" (medians of {repeats} repetitions)" if medians else ""
print(f"# The cold start (BM_DamBreak, the first steps after the release), {ctx['date']}, {ctx['num_cpus']} CPUs at {ctx['mhz_per_cpu']} MHz,"
      f" load average {' '.join(f'{x:.2f}' for x in ctx.get('load_avg', []))}{note}")
print()
print("| dx (m) | threads | particles | ms/step | M particle-steps/s | fluid pairs | boundary | neighbours | integrate | RSS (B/particle) | peak RSS (B/particle) |")
print("|---|---|---|---|---|---|---|---|---|---|---|")
builds = [b for b in rows if b["run_name"].startswith("BM_NeighbourBuild")]
phases = [b for b in rows if b["run_name"].startswith("BM_RatePhases")]
rows = [b for b in rows if b["run_name"].startswith("BM_DamBreak")]
for b in rows:
    if b.get("run_type") == "aggregate" and b.get("aggregate_name") != "median":
        continue
    parts = dict(p.split(":") for p in b["run_name"].split("/")[1:] if ":" in p)
    dx = int(parts["dx_um"]) * 1e-6
    print(f"| {dx:g} | {parts['threads']} | {b['particles']:.0f} | {b['real_time']:.3g} | "
          f"{b['particle_steps/s'] / 1e6:.2f} | {b['share_fluid_forces']:.0%} | "
          f"{b['share_boundary_force']:.0%} | {b['share_neighbours']:.0%} | {b['share_integrate']:.0%} | "
          f"{b['rss_B/particle']:.0f} | {b['peak_B/particle']:.0f} |")
print()
print("The Verlet list's build alone (BM_NeighbourBuild): t = 0 the loaded lattice, t > 0 the moving flow")
print()
print("| dx (m) | threads | t (s) | grid order first | fluid particles | ms per build | M particles/s |")
print("|---|---|---|---|---|---|---|")
for b in builds:
    if b.get("run_type") == "aggregate" and b.get("aggregate_name") != "median":
        continue
    parts = dict(p.split(":") for p in b["run_name"].split("/")[1:] if ":" in p)
    print(f"| {int(parts['dx_um']) * 1e-6:g} | {parts['threads']} | {int(parts['t_ms']) * 1e-3:g} | "
          f"{'yes' if parts.get('ordered') == '1' else 'no'} | {b['particles']:.0f} | {b['real_time'] / 1e3:.3g} | {b['particles/s'] / 1e6:.2f} |")
print()
print("One rate evaluation's phases alone (BM_RatePhases), the moving flow at t = 0.3 s, us an evaluation")
print()
print("| dx (m) | threads | grid order first | particles | neighbours (check) | pressure | fluid pairs | boundary |")
print("|---|---|---|---|---|---|---|---|")
for b in phases:
    if b.get("run_type") == "aggregate" and b.get("aggregate_name") != "median":
        continue
    parts = dict(p.split(":") for p in b["run_name"].split("/")[1:] if ":" in p)
    print(f"| {int(parts['dx_um']) * 1e-6:g} | {parts['threads']} | "
          f"{'yes' if parts.get('ordered') == '1' else 'no'} | {b['particles']:.0f} | "
          f"{b['neighbours_us']:.4g} | {b['pressure_us']:.4g} | {b['fluid_forces_us']:.4g} | "
          f"{b['boundary_force_us']:.4g} |")
PYEOF
