// Solver cost: one full time step of each shipped case at the paper's resolution, one rate
// evaluation, and the particle-layout question (one array per coordinate vs an array of
// Eigen::Vector2d) on the same neighbour loop.
#include "fluid_pairs.hpp"
#include "sph/kernel.hpp"
#include "sph/neighbour_grid.hpp"
#include "sph/neighbour_list.hpp"
#include "sph/physics.hpp"
#include "sph/rates.hpp"
#include "sph/run/checkpoint.hpp"
#include "sph/run/driver.hpp"
#include "sph/run/run_directory.hpp"

#include <Eigen/Core>
#include <algorithm>
#include <benchmark/benchmark.h>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <map>
#include <memory>
#include <numeric>
#include <omp.h>
#include <string>
#include <utility>
#include <vector>
#if __has_include(<valgrind/callgrind.h>)
#include <valgrind/callgrind.h>
#else
#define CALLGRIND_START_INSTRUMENTATION
#define CALLGRIND_STOP_INSTRUMENTATION
#endif

namespace {

const std::string kCases = std::string(SPH_SOURCE_DIR) + "/cases/";

/// A case relaxed briefly and run to t = `t_end` s (0.1 s unless given) by the run driver, so
/// the step is measured on a moving flow; `extra` are further --set overrides.
struct MovingCase {
    std::unique_ptr<sph::Scene> scene; // the driver keeps a reference: it must not move
    std::unique_ptr<sph::run::Driver> driver;
    sph::Simulation* operator->() { return &driver->simulation(); }
};
MovingCase movingCase(const std::string& name, double t_end = 0.1,
                      const std::vector<std::string>& extra = {}) {
    std::vector<sph::Override> overrides = {sph::parseOverride("time.relax=0.05"),
                                            sph::parseOverride("time.end=" + std::to_string(t_end)),
                                            sph::parseOverride("output.times=[]")};
    for (const auto& e : extra)
        overrides.push_back(sph::parseOverride(e));
    MovingCase c{std::make_unique<sph::Scene>(sph::loadScene(kCases + name + ".toml", overrides)),
                 nullptr};
    c.driver = std::make_unique<sph::run::Driver>(*c.scene);
    c.driver->run();
    return c;
}

void BM_Step(benchmark::State& state, const std::string& name) {
    auto sim = movingCase(name);
    for (auto _ : state)
        sim->step();
    state.counters["particles"] = double(sim->particles().size());
    state.counters["steps/s"] =
        benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK_CAPTURE(BM_Step, dam_break, std::string("dam_break"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Step, bore, std::string("bore"))->Unit(benchmark::kMillisecond);

/// The shipped dam break at particle spacing `dx` (m), with no relaxation (the gate goes at
/// t = 0) and no outputs.
sph::Scene damBreakAt(double dx) {
    return sph::loadScene(kCases + "dam_break.toml",
                          {sph::parseOverride("particles.dx=" + std::to_string(dx)),
                           sph::parseOverride("time.relax=0"),
                           sph::parseOverride("output.times=[]")});
}

/// A "VmRSS:" or "VmHWM:" line of /proc/self/status, in bytes (0 if it cannot be read).
long residentBytes(const char* field) {
    long kb = 0;
    if (std::FILE* f = std::fopen("/proc/self/status", "r")) {
        char line[256];
        const std::size_t len = std::strlen(field);
        while (std::fgets(line, sizeof line, f))
            if (std::strncmp(line, field, len) == 0) {
                kb = std::strtol(line + len, nullptr, 10);
                break;
            }
        std::fclose(f);
    }
    return kb * 1024;
}

/// Steps `sim` once per benchmark iteration and sets the counters every stepping benchmark
/// reports: all particles (fluid and boundary) times steps per second, and each phase's share of
/// the timed steps (the Shepard phase only where `shepard`).
/// Under `valgrind --tool=callgrind --instr-atstart=no` the timed steps alone are instrumented
/// (their instructions and, with --cache-sim=yes, their cache misses), the setup runs
/// uninstrumented; outside valgrind the requests are a few instructions.
void stepAndCount(benchmark::State& state, sph::Simulation& sim, bool shepard = true) {
    const sph::PhaseTimes before = sim.phaseTimes();
    CALLGRIND_START_INSTRUMENTATION;
    for (auto _ : state)
        sim.step();
    CALLGRIND_STOP_INSTRUMENTATION;
    const double n = double(sim.storedParticles().size());
    state.counters["particles"] = n;
    state.counters["particle_steps/s"] =
        benchmark::Counter(n * double(state.iterations()), benchmark::Counter::kIsRate);
    double total = 0;
    for (int p = 0; p < sph::PhaseTimes::Count; ++p)
        total += sim.phaseTimes().seconds[p] - before.seconds[p];
    for (int p = 0; p < sph::PhaseTimes::Count; ++p)
        if (shepard || p != sph::PhaseTimes::Shepard)
            state.counters["share_" + std::string(sph::PhaseTimes::names[p])] =
                (sim.phaseTimes().seconds[p] - before.seconds[p]) / std::max(total, 1e-300);
}

/// The cold start: throughput on the dam break at a chosen dx (range(0), in micrometres) and
/// thread count (range(1)): the shipped case with no relaxation (the gate goes at t = 0), timed
/// over its first 40 steps (10 at 1 M particles), so every resolution is measured in the same
/// physical state: the column just released, nearly at rest, the list hardly ever rebuilt and the
/// walls barely loaded (a real run is BM_RealRun). (A moving flow, where approach and
/// separation of pairs are mixed, is BM_Step: the paper's resolution at t = 0.1 s.) Counters: all
/// particles (fluid and boundary) times steps per second, each phase's share of the step, and
/// the process's resident memory per particle. The 1 M-particle point is dx = 500 um
/// (1000 x 1000 fluid particles in the 0.5 m column).
void BM_DamBreak(benchmark::State& state) {
    omp_set_num_threads(int(state.range(1)));
    sph::Scene scene = damBreakAt(double(state.range(0)) * 1e-6);
    sph::run::Driver driver(scene, std::move(scene.particles)); // as `sphmovie run` does
    sph::Simulation& sim = driver.simulation();
    sim.step(); // the first step builds the neighbour list from scratch
    stepAndCount(state, sim, false);
    const double n = double(sim.storedParticles().size());
    // Resident memory now, and the process's peak (VmHWM: the case's loading and first
    // neighbour build included, and any earlier benchmark's in the same process, so it means
    // what it says for a point run alone: bench/run.sh runs the 1 M-particle point so). Bytes
    // per particle mean what they say where the particles dominate the process (1 M).
    state.counters["rss_B/particle"] = double(residentBytes("VmRSS:")) / n;
    state.counters["peak_B/particle"] = double(residentBytes("VmHWM:")) / n;
    omp_set_num_threads(omp_get_num_procs());
}
BENCHMARK(BM_DamBreak)
    ->ArgsProduct({{20000, 10000, 5000, 2500, 1250}, {1, 2}})
    ->ArgNames({"dx_um", "threads"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(40);
BENCHMARK(BM_DamBreak)
    ->Args({500, 2})
    ->ArgNames({"dx_um", "threads"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(10);

/// The timed steps of a real-run point: `steps`, or $SPH_BENCH_STEPS when set (fewer steps for
/// a run under callgrind).
int realRunSteps(int steps) {
    const char* env = std::getenv("SPH_BENCH_STEPS");
    return env && *env ? std::max(1, std::atoi(env)) : steps;
}

/// `driver`'s case (the file `case_file`, loaded with `case_sha`) at time.end, its run from
/// the start computed once (on the threads set now) and kept as a checkpoint in
/// $SPH_BENCH_CACHE (default bench_cache/ beside this binary), named by `name` (the case, dx and
/// the time) and the case file's SHA-256, so every repetition and every later invocation
/// starts from the same particles (delete the folder to recompute it; A/B comparisons of two
/// builds can share it through SPH_BENCH_CACHE).
void startFromCache(sph::run::Driver& driver, const std::string& name,
                    const std::string& case_sha) {
    const char* env = std::getenv("SPH_BENCH_CACHE");
    const std::filesystem::path dir =
        env && *env ? std::filesystem::path(env)
                    : std::filesystem::read_symlink("/proc/self/exe").parent_path() / "bench_cache";
    const std::filesystem::path file = dir / (name + "_" + case_sha.substr(0, 12) + ".sphchk");
    if (std::filesystem::exists(file)) {
        try {
            const sph::run::Checkpoint c = sph::run::readCheckpoint(file);
            if (c.case_sha256 == case_sha) {
                driver.resumeFrom(c.state);
                return;
            }
        } catch (const std::exception&) {
            // a checkpoint of another build's format: computed again below
        }
    }
    driver.run();
    std::filesystem::create_directories(dir);
    sph::run::writeCheckpoint(file, {case_sha, driver.simulation().state()});
}

/// `case_name` at dx = `dx_um` um run to t = `t_ms` ms (from the cache of startFromCache),
/// with `extra` further --set overrides.
struct CachedCase {
    std::unique_ptr<sph::Scene> scene; // the driver keeps a reference: it must not move
    std::unique_ptr<sph::run::Driver> driver;
};
CachedCase cachedCase(const std::string& case_name, long dx_um, long t_ms,
                      const std::vector<std::string>& extra = {}) {
    const std::string case_file = kCases + case_name + ".toml";
    std::vector<sph::Override> overrides = {
        sph::parseOverride("particles.dx=" + std::to_string(double(dx_um) * 1e-6)),
        sph::parseOverride("time.end=" + std::to_string(double(t_ms) * 1e-3)),
        sph::parseOverride("output.times=[]")};
    for (const auto& e : extra)
        overrides.push_back(sph::parseOverride(e));
    CachedCase c;
    c.scene = std::make_unique<sph::Scene>(sph::loadScene(case_file, overrides));
    c.driver = std::make_unique<sph::run::Driver>(*c.scene, std::move(c.scene->particles));
    startFromCache(*c.driver,
                   case_name + "_dx" + std::to_string(dx_um) + "um_t" + std::to_string(t_ms) + "ms",
                   sph::run::sha256Hex(sph::run::readTextFile(case_file)));
    return c;
}

/// Steps `sim` as a run steps it (list builds, wall terms and guards count as they do in
/// `sphmovie run`) once per iteration, with stepAndCount's counters, list builds per step and
/// the times the steps ran from and to.
void realSteps(benchmark::State& state, sph::Simulation& sim) {
    const std::size_t builds_before = sim.neighbourBuilds();
    const double t0 = sim.time();
    stepAndCount(state, sim);
    state.counters["builds/step"] =
        double(sim.neighbourBuilds() - builds_before) / double(state.iterations());
    // Per fluid particle, what the pair loop's cost goes with: the boundary particles, which
    // particle_steps/s counts, are 14 % of the particles at dx = 0.005 and 3 % at 1 M.
    const double n_fluid = double(sim.storedParticles().n_fluid);
    state.counters["fluid_steps/s"] =
        benchmark::Counter(n_fluid * double(state.iterations()), benchmark::Counter::kIsRate);
    state.counters["entries/fluid"] = double(sim.neighbourEntries()) / n_fluid;
    state.counters["t_start_s"] = t0;
    state.counters["t_end_s"] = sim.time();
}

/// The real run: the default dam break (time.relax = 0) at dx = range(0) um on range(1) threads,
/// from its state at t = 0.3 s (the surge has gone over the obstacle and runs up the far wall:
/// both walls and the obstacle loaded, the list rebuilt every few steps), stepped 200 times
/// (realSteps). The state at 0.3 s comes from startFromCache's cache. 12 k particles at
/// dx = 0.005, 45 k at 0.0025; finer is BM_RealRunRefined.
void BM_RealRun(benchmark::State& state) {
    omp_set_num_threads(int(state.range(1)));
    CachedCase c = cachedCase("dam_break", long(state.range(0)), 300, {"time.relax=0"});
    realSteps(state, c.driver->simulation());
    omp_set_num_threads(omp_get_num_procs());
}
BENCHMARK(BM_RealRun)
    ->ArgsProduct({{10000, 5000, 2500}, {1, 2}})
    ->ArgNames({"dx_um", "threads"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(realRunSteps(200));

/// The fluid particles of `s` renumbered in the order of the cells of side `cell` (m) over `box`
/// they are in, row by row from the bottom, in their order within a cell: what a reordering of
/// the particles by cell would give (the ids change; the boundary stays as it is).
void sortFluidByCell(sph::ParticleSet& s, double cell, const sph::Bounds& box) {
    const std::size_t n = s.n_fluid;
    const auto columns = static_cast<std::int64_t>(std::ceil((box.xmax - box.xmin) / cell)) + 1;
    std::vector<std::int64_t> key(n);
    for (std::size_t i = 0; i < n; ++i)
        key[i] = static_cast<std::int64_t>(std::floor((s.y[i] - box.ymin) / cell)) * columns +
                 static_cast<std::int64_t>(std::floor((s.x[i] - box.xmin) / cell));
    std::vector<std::size_t> order(n);
    for (std::size_t i = 0; i < n; ++i)
        order[i] = i;
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t a, std::size_t b) { return key[a] < key[b]; });
    const auto permute = [&](auto& v) {
        if (v.size() < n)
            return;
        auto old = v;
        for (std::size_t i = 0; i < n; ++i)
            v[i] = old[order[i]];
    };
    permute(s.x);
    permute(s.y);
    permute(s.u);
    permute(s.v);
    permute(s.rho);
    permute(s.e);
    permute(s.kind);
    permute(s.lost);
    permute(s.gate);
}

/// The real run at scale, by refinement (reaching t = 0.3 s by simulation at 1 M particles
/// takes far too long for a benchmark): the default dam break's state at t = 0.3 s at
/// dx = 2500 um (BM_RealRun's, from its cache) carried onto the lattice of dx = 2500 / range(0)
/// um. Each fluid particle of the fine lattice (the case loaded at the fine dx, its own walls,
/// obstacle and particle ids) takes the state of the coarse particle whose lattice cell held it
/// at t = 0: that particle's position at 0.3 s plus the fine particle's offset in the cell at
/// t = 0, its velocity, density and loss. So the fine particles' ids lie in the flow as the
/// coarse run's deformation has carried the coarse lattice, k x k particles a cell moving as one
/// (a fine run's own 0.3 s, its splashes at the fine scale, are not there). The gate is
/// removed, the clock starts at 0 (nothing in the case depends on it after the release), and
/// 20 untimed steps let the velocity steps between the cells' blocks and the walls' layers
/// settle before 200 steps (100 at 1 M particles) are timed on range(1) threads (realSteps;
/// the peak memory as BM_DamBreak's, meaningful where the point runs in a process of its own:
/// bench/run.sh runs the 170 k and the 1 M points so). range(0) = k = 2: 170 k particles
/// (dx = 1250 um); 5: 1.0 M (dx = 500 um, as BM_DamBreak's 1 M point); 1: the coarse state
/// itself (45 k particles)
/// through the same path. range(2) = 1: the fine particles renumbered by the cells of 2h they
/// are in before the first step (sortFluidByCell), the flow then scrambling them for the 220
/// steps: how much of the cost is the order the particles are in memory.
void BM_RealRunRefined(benchmark::State& state) {
    constexpr long kCoarseUm = 2500;
    const long k = long(state.range(0));
    omp_set_num_threads(int(state.range(1)));
    sph::ParticleSet coarse_start;
    sph::SimulationState coarse_now;
    {
        CachedCase c = cachedCase("dam_break", kCoarseUm, 300, {"time.relax=0"});
        coarse_start = sph::loadScene(kCases + "dam_break.toml",
                                      {sph::parseOverride("particles.dx=" +
                                                          std::to_string(double(kCoarseUm) * 1e-6)),
                                       sph::parseOverride("output.times=[]")})
                           .particles;
        coarse_now = c.driver->simulation().state();
    }
    const double dxc = double(kCoarseUm) * 1e-6;
    sph::Scene scene =
        sph::loadScene(kCases + "dam_break.toml",
                       {sph::parseOverride("particles.dx=" + std::to_string(dxc / double(k))),
                        sph::parseOverride("time.relax=0"), sph::parseOverride("output.times=[]")});
    sph::ParticleSet& fine = scene.particles;
    {
        const sph::ParticleSet& cn = coarse_now.particles;
        // The lattice's columns and rows by rank (its rows are compressed to their hydrostatic
        // density, so the rows of the two lattices do not nest by height): the fine particle in
        // column c, row r is in the coarse cell of column c / k, row r / k.
        const auto ranks = [](const std::vector<double>& v, std::size_t n) {
            std::vector<double> u(v.begin(), v.begin() + long(n));
            std::sort(u.begin(), u.end());
            u.erase(std::unique(u.begin(), u.end()), u.end());
            std::vector<long> r(n);
            for (std::size_t i = 0; i < n; ++i)
                r[i] = long(std::lower_bound(u.begin(), u.end(), v[i]) - u.begin());
            return std::pair(r, long(u.size()));
        };
        const auto [ccol, nccol] = ranks(coarse_start.x, coarse_start.n_fluid);
        const auto [crow, ncrow] = ranks(coarse_start.y, coarse_start.n_fluid);
        const auto [fcol, nfcol] = ranks(fine.x, fine.n_fluid);
        const auto [frow, nfrow] = ranks(fine.y, fine.n_fluid);
        if (nfcol != k * nccol || nfrow != k * ncrow ||
            fine.n_fluid != std::size_t(k * k) * coarse_start.n_fluid) {
            state.SkipWithError("the fine lattice is not the coarse one's k x k refinement");
            return;
        }
        std::map<std::pair<long, long>, std::size_t> parent_of;
        for (std::size_t p = 0; p < coarse_start.n_fluid; ++p)
            parent_of[{ccol[p], crow[p]}] = p;
        for (std::size_t f = 0; f < fine.n_fluid; ++f) {
            const auto it = parent_of.find({fcol[f] / k, frow[f] / k});
            if (it == parent_of.end()) {
                state.SkipWithError("a fine particle outside the coarse lattice");
                return;
            }
            const std::size_t p = it->second;
            fine.x[f] = cn.x[p] + (fine.x[f] - coarse_start.x[p]);
            fine.y[f] = cn.y[p] + (fine.y[f] - coarse_start.y[p]);
            fine.u[f] = cn.u[p];
            fine.v[f] = cn.v[p];
            fine.rho[f] = cn.rho[p];
            fine.lost[f] = cn.lost[p];
        }
        for (std::size_t i = fine.n_fluid; i < fine.size(); ++i)
            fine.lost[i] = fine.lost[i] | fine.gate[i]; // the gate removed, as at t = 0
    }
    coarse_start = {};
    coarse_now = {};
    if (state.range(2) != 0)
        sortFluidByCell(fine, 2.0 * scene.solver.h(), scene.domain);
    sph::run::Driver driver(scene, std::move(scene.particles));
    sph::Simulation& sim = driver.simulation();
    for (int s = 0; s < 20; ++s)
        sim.step();
    realSteps(state, sim);
    state.counters["lost"] = double(sim.lostCount());
    const double n = double(sim.storedParticles().size());
    state.counters["rss_B/particle"] = double(residentBytes("VmRSS:")) / n;
    state.counters["peak_B/particle"] = double(residentBytes("VmHWM:")) / n;
    omp_set_num_threads(omp_get_num_procs());
}
BENCHMARK(BM_RealRunRefined)
    ->ArgsProduct({{1, 2}, {1, 2}, {0, 1}})
    ->ArgNames({"k", "threads", "sorted"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(realRunSteps(200));
BENCHMARK(BM_RealRunRefined)
    ->ArgsProduct({{5}, {1, 2}, {0, 1}})
    ->ArgNames({"k", "threads", "sorted"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(realRunSteps(100));

/// A moving wall's real run: the piston wave-maker (cases/wavemaker.toml, its relaxation as the
/// case has it) at dx = range(0) um on range(1) threads, from its state at t = 2 s (the paddle
/// at full stroke since 1.5 s, the first waves halfway down the flume), stepped 200 times
/// (realSteps): the paddle's particles placed at every rate evaluation, the boundary grids
/// re-sorted and the wall pairs rebuilt as the paddle moves. The state at 2 s from
/// startFromCache's cache.
void BM_RealRunWavemaker(benchmark::State& state) {
    omp_set_num_threads(int(state.range(1)));
    CachedCase c = cachedCase("wavemaker", long(state.range(0)), 2000);
    realSteps(state, c.driver->simulation());
    omp_set_num_threads(omp_get_num_procs());
}
BENCHMARK(BM_RealRunWavemaker)
    ->ArgsProduct({{10000, 5000}, {1, 2}})
    ->ArgNames({"dx_um", "threads"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(realRunSteps(200));

/// The fluid neighbour list's build alone (the grid's counting sort, then every particle's
/// search), on the dam break at dx = range(0) um and range(1) threads, at t = range(2) ms: the
/// moving flow of the default run (no relaxation; startFromCache's cache, as BM_RealRun's), or
/// at t = 0 the loaded lattice, whose regular pattern of neighbours within reach a branch
/// predictor learns (a moving flow's it does not). A run rebuilds the list every few steps
/// (run.json's neighbour_builds): the default dam break (dx = 0.01 m), 1 306 times in 5 889
/// steps. range(3) = 1: the particles stored in the grid's order first, and each build
/// preceded by gridOrder with their ids as the key, as a Simulation rebuilds (its renumbering
/// left out: the order stays the same); 0: the particles as they are stored, the grid sorted
/// by the build.
void BM_NeighbourBuild(benchmark::State& state) {
    omp_set_num_threads(int(state.range(1)));
    const double dx = double(state.range(0)) * 1e-6;
    MovingCase c;
    if (state.range(2) > 0) {
        CachedCase cached =
            cachedCase("dam_break", long(state.range(0)), long(state.range(2)), {"time.relax=0"});
        c.scene = std::move(cached.scene);
        c.driver = std::move(cached.driver);
    } else {
        c.scene = std::make_unique<sph::Scene>(damBreakAt(dx));
        c.driver = std::make_unique<sph::run::Driver>(*c.scene);
    }
    sph::ParticleSet s = c->particles();
    const double h = c->config().h();
    sph::NeighbourList list;
    const bool ordered = state.range(3) == 1;
    // The particles' ids, which order each cell as a Simulation's do: their indices as stored,
    // then carried through the renumbering.
    std::vector<std::uint32_t> order, ids(s.n_fluid);
    std::iota(ids.begin(), ids.end(), 0u);
    if (ordered) {
        list.gridOrder(s.x.data(), s.y.data(), s.n_fluid, s.lost.data(), 2.0 * h,
                       sph::kNeighbourSkin * h, c->domain(), ids.data(), order);
        order.resize(s.n_fluid);
        std::vector<double> spare;
        sph::renumberParticles(s, order, spare);
        ids = order;
    }
    for (auto _ : state) {
        if (ordered)
            list.gridOrder(s.x.data(), s.y.data(), s.n_fluid, s.lost.data(), 2.0 * h,
                           sph::kNeighbourSkin * h, c->domain(), ids.data(), order);
        list.build(s.x.data(), s.y.data(), s.n_fluid, s.lost.data(), 0, 2.0 * h,
                   sph::kNeighbourSkin * h, c->domain());
        benchmark::ClobberMemory();
    }
    state.counters["particles"] = double(s.n_fluid);
    state.counters["particles/s"] = benchmark::Counter(
        double(s.n_fluid) * double(state.iterations()), benchmark::Counter::kIsRate);
    omp_set_num_threads(omp_get_num_procs());
}
BENCHMARK(BM_NeighbourBuild)
    ->ArgsProduct({{10000, 5000}, {1, 2}, {0, 300}, {0, 1}})
    ->ArgNames({"dx_um", "threads", "t_ms", "ordered"})
    ->Unit(benchmark::kMicrosecond)
    ->UseRealTime();
BENCHMARK(BM_NeighbourBuild)
    ->ArgsProduct({{500}, {1, 2}, {0}, {0, 1}})
    ->ArgNames({"dx_um", "threads", "t_ms", "ordered"})
    ->Unit(benchmark::kMicrosecond)
    ->UseRealTime();

/// The grid's counting sort alone (NeighbourGrid::build), on BM_RealRun's state (the dam break
/// at dx = 0.005 m from t = 0.3 s, from its cache), on the main thread (the build is serial; the
/// team waits for it in a run). The state is the one the run's next rebuild sorts: stepped
/// until the list has been rebuilt twice, the particles as they were after the step before the
/// second (stored in the order of the first, as the Simulation stores them, and moved since,
/// some into other cells) with their ids. range(0) = 0: the fluid grid as gridOrder builds it
/// at every list rebuild (cell 2h + skin, the lost particles skipped, the ids as the key); 1:
/// the boundary grid of a scene with moving walls (the fluid skipped, no key, cell 2h). Under
/// `valgrind --tool=callgrind --instr-atstart=no` the timed builds alone are instrumented.
void BM_GridBuild(benchmark::State& state) {
    CachedCase c = cachedCase("dam_break", 5000, 300, {"time.relax=0"});
    sph::Simulation& sim = c.driver->simulation();
    const double h = sim.config().h();
    const double reach = 2.0 * h + sph::kNeighbourSkin * h;
    const std::size_t builds = sim.neighbourBuilds();
    sph::ParticleSet s;
    std::vector<std::uint32_t> ids;
    while (sim.neighbourBuilds() < builds + 2) {
        s = sim.storedParticles();
        ids = sim.fluidIds();
        sim.step();
    }
    const bool boundary = state.range(0) == 1;
    std::vector<std::uint8_t> skip(s.size());
    for (std::size_t i = 0; i < s.size(); ++i)
        skip[i] = i < s.n_fluid || s.lost[i] != 0;
    sph::NeighbourGrid grid;
    CALLGRIND_START_INSTRUMENTATION;
    for (auto _ : state) {
        if (boundary)
            grid.build(s.x.data(), s.y.data(), s.size(), skip.data(), 2.0 * h, sim.domain());
        else
            grid.build(s.x.data(), s.y.data(), s.n_fluid, s.lost.data(), reach, sim.domain(),
                       ids.data());
        benchmark::ClobberMemory();
    }
    CALLGRIND_STOP_INSTRUMENTATION;
    state.counters["particles"] = double(grid.sorted().size());
    state.counters["ns/particle"] =
        benchmark::Counter(double(grid.sorted().size()) * double(state.iterations()),
                           benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_GridBuild)->Arg(0)->Arg(1)->ArgName("boundary")->Unit(benchmark::kMicrosecond);

/// One rate evaluation's phases alone, on the moving flow of the dam break at dx = range(0) um and
/// t = 0.3 s, on range(1) threads: the same particles evaluated again and again (the neighbour
/// list stays valid, so "neighbours" is its validity check alone; BM_NeighbourBuild is the
/// build), each phase's microseconds an evaluation as a counter. For A/B comparisons of one
/// phase with less noise than a run: the cold-start BM_DamBreak hardly exercises the walls and
/// the list, a run mixes everything. range(2) = 1: the list built as a Simulation builds it,
/// the fluid particles renumbered into its grid order first (the in-order build, the pair
/// loop's stored-in-order path: the state a run evaluates); 0: the particles as the case
/// stores them (a build with ranks, the loop reading through the grid's order).
void BM_RatePhases(benchmark::State& state) {
    omp_set_num_threads(int(state.range(1)));
    MovingCase c = movingCase("dam_break", 0.3,
                              {"particles.dx=" + std::to_string(double(state.range(0)) * 1e-6)});
    sph::ParticleSet s = c->particles();
    sph::RateEvaluator evaluator(c->config(), s, c->domain());
    sph::Rates rates;
    std::vector<double> spare;
    const sph::FluidReorder renumber = [&](const std::vector<std::uint32_t>& from) {
        sph::renumberParticles(s, from, spare);
    };
    // Builds the list and the wall pairs (renumbering the particles first, range(2) = 1).
    evaluator.evaluate(s, rates, nullptr, false, state.range(2) ? renumber : sph::FluidReorder());
    sph::PhaseTimes times;
    for (auto _ : state) {
        evaluator.evaluate(s, rates, &times);
        benchmark::ClobberMemory();
    }
    const double per = 1e6 / double(state.iterations());
    for (const auto p : {sph::PhaseTimes::Neighbours, sph::PhaseTimes::Pressure,
                         sph::PhaseTimes::FluidForces, sph::PhaseTimes::BoundaryForce})
        state.counters[std::string(sph::PhaseTimes::names[p]) + "_us"] = times.seconds[p] * per;
    state.counters["particles"] = double(s.size());
    omp_set_num_threads(omp_get_num_procs());
}
BENCHMARK(BM_RatePhases)
    ->ArgsProduct({{10000, 5000}, {1, 2}, {1, 0}})
    ->ArgNames({"dx_um", "threads", "ordered"})
    ->Unit(benchmark::kMicrosecond)
    ->UseRealTime();

/// The fluid pairs alone (the fluid_forces phase's loop, fluidPairRates) in each of the loops
/// that can run the default terms, range(0) = 0: the portable loop, 1: AVX2, 2: AVX-512 (skipped
/// where the CPU lacks it), on one thread, on BM_RealRun's state (the dam break at dx = 0.005 m,
/// t = 0.3 s, from its cache): the same particles and lists evaluated again and again, the
/// pressures computed once; range(1) = 1: the particles stored in the list's grid order first,
/// as a Simulation stores them after each build (0: in id order). For A/B comparisons of the
/// loops within one process.
void BM_PairLoop(benchmark::State& state) {
    constexpr sph::PairLoop kLoops[] = {sph::PairLoop::Portable, sph::PairLoop::Avx2,
                                        sph::PairLoop::Avx512};
    if (!sph::choosePairLoop(kLoops[state.range(0)])) {
        state.SkipWithError("this CPU cannot run the loop");
        return;
    }
    omp_set_num_threads(1);
    CachedCase c = cachedCase("dam_break", 5000, 300, {"time.relax=0"});
    const sph::Simulation& sim = c.driver->simulation();
    sph::ParticleSet s = sim.particles();
    const sph::SolverConfig& cfg = sim.config();
    sph::NeighbourList list;
    const double h = cfg.h();
    if (state.range(1) == 1) {
        std::vector<std::uint32_t> order;
        list.gridOrder(s.x.data(), s.y.data(), s.n_fluid, s.lost.data(), 2.0 * h,
                       sph::kNeighbourSkin * h, sim.domain(), nullptr, order);
        order.resize(s.n_fluid);
        std::vector<double> spare;
        sph::renumberParticles(s, order, spare);
    }
    list.build(s.x.data(), s.y.data(), s.n_fluid, s.lost.data(), 0, 2.0 * h,
               sph::kNeighbourSkin * h, sim.domain());
    std::vector<double> pressure(s.n_fluid);
    for (std::size_t i = 0; i < s.n_fluid; ++i)
        pressure[i] = sph::pressureFromDensity(s.rho[i], cfg.physics);
    sph::Rates rates;
    rates.resize(s.n_fluid, false, false);
    const sph::ActiveTerms terms = sph::activeTerms(cfg.physics);
    // The rows' shares carried from one evaluation to the next, as the rate evaluator carries
    // them (without, each call would count the list's entries again to share the rows).
    sph::PairRowShares shares;
    for (auto _ : state) {
        sph::fluidPairRates(s, cfg, terms, list, pressure, rates, &shares);
        benchmark::ClobberMemory();
    }
    const std::size_t pairs = list.entries();
    state.counters["particles"] = double(s.n_fluid);
    state.counters["ns/pair"] =
        benchmark::Counter(double(pairs) * double(state.iterations()),
                           benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
    sph::choosePairLoop(std::nullopt);
    omp_set_num_threads(omp_get_num_procs());
}
BENCHMARK(BM_PairLoop)
    ->ArgsProduct({{0, 1, 2}, {0, 1}})
    ->ArgNames({"loop", "stored"})
    ->Unit(benchmark::kMicrosecond)
    ->UseRealTime();

// Layout comparison on the continuity sum of the dam at t = 0.1 s: identical arithmetic, only
// the memory layout of positions and velocities differs.
struct LayoutFixture {
    std::vector<double> x, y, u, v;
    std::vector<Eigen::Vector2d> pos, vel;
    sph::NeighbourGrid grid;
    std::size_t n = 0;
    double support = 0;
    LayoutFixture() {
        auto sim = movingCase("dam_break");
        const auto& s = sim->particles();
        n = s.n_fluid;
        x.assign(s.x.begin(), s.x.begin() + n);
        y.assign(s.y.begin(), s.y.begin() + n);
        u.assign(s.u.begin(), s.u.begin() + n);
        v.assign(s.v.begin(), s.v.begin() + n);
        for (std::size_t i = 0; i < n; ++i) {
            pos.emplace_back(x[i], y[i]);
            vel.emplace_back(u[i], v[i]);
        }
        support = 2.0 * sim->config().h();
        grid.build(x.data(), y.data(), n, nullptr, support, sim->domain());
    }
};

LayoutFixture& fixture() {
    static LayoutFixture f;
    return f;
}

void BM_Layout_SoA(benchmark::State& state) {
    auto& f = fixture();
    const sph::CubicSplineKernel k(f.support / 2);
    std::vector<double> out(f.n);
    for (auto _ : state) {
        for (std::size_t i = 0; i < f.n; ++i) {
            double acc = 0;
            f.grid.forEachCandidate(f.x[i], f.y[i], [&](std::size_t j) {
                const double dx = f.x[i] - f.x[j], dy = f.y[i] - f.y[j];
                const double r2 = dx * dx + dy * dy;
                if (r2 >= f.support * f.support || j == i)
                    return;
                const double r = std::sqrt(r2);
                acc += ((f.u[i] - f.u[j]) * dx + (f.v[i] - f.v[j]) * dy) * k.dWdr(r) / r;
            });
            out[i] = acc;
        }
        benchmark::DoNotOptimize(out.data());
    }
}
BENCHMARK(BM_Layout_SoA)->Unit(benchmark::kMicrosecond);

void BM_Layout_EigenVector2d(benchmark::State& state) {
    auto& f = fixture();
    const sph::CubicSplineKernel k(f.support / 2);
    std::vector<double> out(f.n);
    for (auto _ : state) {
        for (std::size_t i = 0; i < f.n; ++i) {
            double acc = 0;
            const Eigen::Vector2d pi = f.pos[i], vi = f.vel[i];
            f.grid.forEachCandidate(pi.x(), pi.y(), [&](std::size_t j) {
                const Eigen::Vector2d d = pi - f.pos[j];
                const double r2 = d.squaredNorm();
                if (r2 >= f.support * f.support || j == i)
                    return;
                const double r = std::sqrt(r2);
                acc += (vi - f.vel[j]).dot(d) * k.dWdr(r) / r;
            });
            out[i] = acc;
        }
        benchmark::DoNotOptimize(out.data());
    }
}
BENCHMARK(BM_Layout_EigenVector2d)->Unit(benchmark::kMicrosecond);

} // namespace

BENCHMARK_MAIN();
