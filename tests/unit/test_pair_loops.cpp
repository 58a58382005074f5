// The fluid pair loops that can run the default terms (energy and XSPH off), chosen by
// choosePairLoop (fluid_pairs.hpp), on the same states: the AVX-512 and the portable loop must
// give the same bits as the AVX2 loop (their pairs are the same operations on the same operands,
// and each sum takes its terms in the same order: i's in four partial sums, list entry e in
// partial sum e mod 4, an AVX-512 step's low half before its high half; j's neighbour by
// neighbour). The states:
// - the default dam break (dx = 0.01 m) after 0.2 s of its run, the surge at the obstacle:
//   every list length of a real run, both kernels, with and without viscosity and diffusion;
//   once with the list just built and once after the particles have moved without a rebuild
//   (more pairs between the support and the list's reach);
// - a scatter of particles in clumps of every size, whose forward lists have every length from
//   0 to 9 (each four-pair and eight-pair step's every tail, checked) and longer;
// - the dam break's state stored in the grid's order of its list (as a Simulation stores it
//   after each build: the loops then take a list entry for its place in that order), some
//   particles lost (stored after the others), and the same with two particles of different rows
//   swapped (their rows' places no longer the particles' indices, the other rows' still): every
//   loop the same bits, and in grid order the same bits for each particle as in id order.
// A CPU without AVX-512 compares the portable and AVX2 loops; one without AVX2 skips the tests.
#include "fluid_pairs.hpp"
#include "sph/case_settings.hpp"
#include "sph/physics.hpp"
#include "sph/rates.hpp"
#include "sph/run/driver.hpp"
#include "sph/scene.hpp"
#include "wall_terms.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <omp.h>

namespace {

const std::string kCases = std::string(SPH_SOURCE_DIR) + "/cases/";

/// Restores the automatic choice of loop when a test ends, however it ends.
struct AutomaticLoopAfter {
    ~AutomaticLoopAfter() { sph::choosePairLoop(std::nullopt); }
};

/// fluidPairRates' rates of `s` with `loop`, over a list built at `built` (the positions the
/// list was built from: s's own, or earlier ones within half the skin).
sph::Rates pairRates(sph::PairLoop loop, const sph::ParticleSet& s, const sph::SolverConfig& cfg,
                     const sph::NeighbourList& list) {
    EXPECT_TRUE(sph::choosePairLoop(loop));
    std::vector<double> pressure(s.n_fluid);
    for (std::size_t i = 0; i < s.n_fluid; ++i)
        pressure[i] = sph::pressureFromDensity(s.rho[i], cfg.physics);
    sph::Rates r;
    r.resize(s.n_fluid, false, false);
    sph::fluidPairRates(s, cfg, sph::activeTerms(cfg.physics), list, pressure, r);
    return r;
}

void expectSameBits(const std::vector<double>& got, const std::vector<double>& want,
                    const std::string& what) {
    ASSERT_EQ(got.size(), want.size()) << what;
    for (std::size_t i = 0; i < want.size(); ++i)
        ASSERT_EQ(std::bit_cast<std::uint64_t>(got[i]), std::bit_cast<std::uint64_t>(want[i]))
            << what << " of particle " << i << ": " << got[i] << " against " << want[i];
}

/// Every loop the CPU has on `s` (its list built at `built_x`, `built_y`), against the AVX2
/// loop's rates (which the CPU must have).
void compareLoops(const sph::ParticleSet& s, const sph::SolverConfig& cfg, const sph::Bounds& box,
                  const std::vector<double>& built_x, const std::vector<double>& built_y,
                  const std::string& what) {
    AutomaticLoopAfter restore;
    const double h = cfg.h();
    sph::NeighbourList list;
    list.build(built_x.data(), built_y.data(), s.n_fluid, s.lost.data(), 0, 2.0 * h,
               sph::kNeighbourSkin * h, box);
    const sph::Rates avx2 = pairRates(sph::PairLoop::Avx2, s, cfg, list);
    const sph::Rates portable = pairRates(sph::PairLoop::Portable, s, cfg, list);
    expectSameBits(portable.ax, avx2.ax, what + ", portable ax");
    expectSameBits(portable.ay, avx2.ay, what + ", portable ay");
    expectSameBits(portable.drho, avx2.drho, what + ", portable drho");
    if (sph::choosePairLoop(sph::PairLoop::Avx512)) {
        const sph::Rates avx512 = pairRates(sph::PairLoop::Avx512, s, cfg, list);
        expectSameBits(avx512.ax, avx2.ax, what + ", AVX-512 ax");
        expectSameBits(avx512.ay, avx2.ay, what + ", AVX-512 ay");
        expectSameBits(avx512.drho, avx2.drho, what + ", AVX-512 drho");
    }
}

/// The configurations compared: both kernels, with and without viscosity and diffusion.
std::vector<std::pair<std::string, sph::SolverConfig>> variants(const sph::SolverConfig& base) {
    std::vector<std::pair<std::string, sph::SolverConfig>> out;
    for (const sph::KernelType kernel : {sph::KernelType::CubicSpline, sph::KernelType::WendlandC2})
        for (const bool viscosity : {true, false})
            for (const bool diffusion : {true, false}) {
                sph::SolverConfig cfg = base;
                cfg.physics.kernel = kernel;
                if (!viscosity)
                    cfg.physics.alpha = cfg.physics.beta = 0.0;
                if (!diffusion)
                    cfg.physics.delta = 0.0;
                out.emplace_back(std::string(sph::kernelName(kernel)) +
                                     (viscosity ? ", viscosity" : "") +
                                     (diffusion ? ", diffusion" : ""),
                                 cfg);
            }
    return out;
}

/// The default dam break's state after 0.2 s of its run (run once, for every test that reads
/// it): the particles in id order, the configuration and the domain.
struct DamBreakState {
    sph::ParticleSet particles;
    sph::SolverConfig config;
    sph::Bounds domain;
};
const DamBreakState& damBreakAt02() {
    static const DamBreakState state = [] {
        sph::Scene scene =
            sph::loadScene(kCases + "dam_break.toml",
                           {sph::parseOverride("time.relax=0"), sph::parseOverride("time.end=0.2"),
                            sph::parseOverride("output.times=[]")});
        sph::run::Driver driver(scene, std::move(scene.particles));
        driver.run();
        const sph::Simulation& sim = driver.simulation();
        return DamBreakState{sim.particles(), sim.config(), sim.domain()};
    }();
    return state;
}

bool canRun(sph::PairLoop loop) {
    AutomaticLoopAfter restore;
    return sph::choosePairLoop(loop);
}

/// `s` with its fluid particles moved by up to 0.25 of the skin in each coordinate (random, from
/// `seed`): within the list built at s's positions, with more pairs between the support and the
/// list's reach.
sph::ParticleSet movedWithinSkin(const sph::ParticleSet& s, const sph::SolverConfig& cfg,
                                 unsigned seed) {
    sph::ParticleSet moved = s;
    std::mt19937 rng(seed);
    const double skin = sph::kNeighbourSkin * cfg.h();
    std::uniform_real_distribution<double> move(-0.25 * skin, 0.25 * skin);
    for (std::size_t i = 0; i < moved.n_fluid; ++i) {
        moved.x[i] += move(rng);
        moved.y[i] += move(rng);
    }
    return moved;
}

/// `s` renumbered into the grid order of `list` (as a Simulation stores its particles after
/// each build); the order (the new index k holds the particle that was at order[k]).
std::vector<std::uint32_t> storeInGridOrder(sph::ParticleSet& s, sph::NeighbourList& list,
                                            const sph::SolverConfig& cfg, const sph::Bounds& box) {
    const double h = cfg.h();
    std::vector<std::uint32_t> order;
    list.gridOrder(s.x.data(), s.y.data(), s.n_fluid, s.lost.data(), 2.0 * h,
                   sph::kNeighbourSkin * h, box, nullptr, order);
    std::vector<double> spare;
    sph::renumberParticles(s, order, spare);
    return order;
}

} // namespace

TEST(PairLoops, SameBitsOnTheDamBreak) {
    if (!canRun(sph::PairLoop::Avx2))
        GTEST_SKIP() << "this CPU has no AVX2: the portable loop alone runs";
    const DamBreakState& dam = damBreakAt02();
    sph::ParticleSet s = dam.particles;
    ASSERT_GT(s.n_fluid, 2000u);
    const std::vector<double> x0 = s.x, y0 = s.y;
    // The lists' lengths: every remainder of an eight-pair step is there.
    {
        const double h = dam.config.h();
        sph::NeighbourList list;
        list.build(x0.data(), y0.data(), s.n_fluid, s.lost.data(), 0, 2.0 * h,
                   sph::kNeighbourSkin * h, dam.domain);
        std::vector<std::size_t> by_remainder(8, 0);
        for (std::size_t i = 0; i < s.n_fluid; ++i)
            ++by_remainder[list.count(i) % 8];
        for (std::size_t r = 0; r < 8; ++r)
            EXPECT_GT(by_remainder[r], 10u) << "lists of length " << r << " mod 8";
    }
    // Moved without a rebuild: up to 0.35 of the skin from the build's positions.
    const sph::ParticleSet moved = movedWithinSkin(s, dam.config, 3);
    for (const auto& [name, cfg] : variants(dam.config)) {
        compareLoops(s, cfg, dam.domain, x0, y0, name + ", just built");
        compareLoops(moved, cfg, dam.domain, x0, y0, name + ", moved");
    }
}

TEST(PairLoops, SameBitsStoredInGridOrder) {
    if (!canRun(sph::PairLoop::Avx2))
        GTEST_SKIP() << "this CPU has no AVX2: the portable loop alone runs";
    const DamBreakState& dam = damBreakAt02();
    sph::ParticleSet s = dam.particles;
    const std::size_t n = s.n_fluid;
    ASSERT_GT(n, 2000u);
    std::size_t lost = 0;
    for (std::size_t i = 0; i < n; i += 97, ++lost)
        s.lost[i] = 1;
    const sph::SolverConfig& cfg = dam.config;
    const double h = cfg.h(), radius = 2.0 * h, skin = sph::kNeighbourSkin * h;
    // The id-order rates of the AVX2 loop, and the grid order the list's build visits.
    AutomaticLoopAfter restore;
    sph::NeighbourList list;
    list.build(s.x.data(), s.y.data(), n, s.lost.data(), lost, radius, skin, dam.domain);
    const sph::Rates by_id = pairRates(sph::PairLoop::Avx2, s, cfg, list);
    sph::ParticleSet stored = s;
    const std::vector<std::uint32_t> order = storeInGridOrder(stored, list, cfg, dam.domain);
    ASSERT_EQ(order.size(), n);
    for (std::size_t k = n - lost; k < n; ++k)
        ASSERT_TRUE(stored.lost[k]) << "a lost particle is stored after the others";
    compareLoops(stored, cfg, dam.domain, stored.x, stored.y, "stored in grid order");
    for (const sph::PairLoop loop :
         {sph::PairLoop::Portable, sph::PairLoop::Avx2, sph::PairLoop::Avx512}) {
        if (!canRun(loop))
            continue;
        sph::NeighbourList ordered;
        ordered.build(stored.x.data(), stored.y.data(), n, stored.lost.data(), lost, radius, skin,
                      dam.domain);
        ASSERT_EQ(ordered.grid().sorted().size(), n - lost);
        for (std::size_t k = 0; k < n - lost; ++k)
            ASSERT_EQ(ordered.grid().sorted()[k], k) << "the grid order is the storage order";
        const sph::Rates r = pairRates(loop, stored, cfg, ordered);
        std::vector<double> ax(n), ay(n), drho(n);
        for (std::size_t k = 0; k < n; ++k) {
            ax[order[k]] = r.ax[k];
            ay[order[k]] = r.ay[k];
            drho[order[k]] = r.drho[k];
        }
        const std::string what = "loop " + std::to_string(static_cast<int>(loop)) +
                                 " in grid order against the AVX2 loop in id order";
        expectSameBits(ax, by_id.ax, what + ", ax");
        expectSameBits(ay, by_id.ay, what + ", ay");
        expectSameBits(drho, by_id.drho, what + ", drho");
    }
    // Two particles of rows far apart swapped: their rows' places are not their indices.
    sph::ParticleSet swapped = stored;
    const std::size_t a = (n - lost) / 5, b = 4 * (n - lost) / 5;
    for (std::vector<double>* v : {&swapped.x, &swapped.y, &swapped.u, &swapped.v, &swapped.rho})
        std::swap((*v)[a], (*v)[b]);
    compareLoops(swapped, cfg, dam.domain, swapped.x, swapped.y, "two particles swapped");
}

TEST(PairLoops, SameBitsWithRecordsInRings) {
    // The intrinsics loops' records in each thread's ring (chooseRecordRings; a flow from
    // 65 536 particles on runs so) and in one array, on 1 to 4 threads, against the portable
    // loop: the dam break stored in its grid order (as a Simulation stores it) and moved
    // without a rebuild. Its 33 rows of cells give each thread's ring several turns, and the odd
    // rows at the edges of each thread's share make their records again.
    if (!canRun(sph::PairLoop::Avx2))
        GTEST_SKIP() << "this CPU has no AVX2: the portable loop alone runs";
    const DamBreakState& dam = damBreakAt02();
    sph::ParticleSet s = dam.particles;
    const std::size_t n = s.n_fluid;
    const sph::SolverConfig& cfg = dam.config;
    const double h = cfg.h(), radius = 2.0 * h, skin = sph::kNeighbourSkin * h;
    struct DefaultsAfter { // however the test ends
        int threads = omp_get_max_threads();
        ~DefaultsAfter() {
            sph::chooseRecordRings(std::nullopt);
            sph::choosePairLoop(std::nullopt);
            omp_set_num_threads(threads);
        }
    } restore;
    sph::NeighbourList list;
    storeInGridOrder(s, list, cfg, dam.domain);
    list.build(s.x.data(), s.y.data(), n, s.lost.data(), 0, radius, skin, dam.domain);
    ASSERT_GT(list.grid().rows(), 20);
    sph::ParticleSet moved = movedWithinSkin(s, cfg, 5);
    for (const sph::ParticleSet* state : {&s, &moved}) {
        const std::string what = state == &s ? "just built" : "moved";
        const sph::Rates portable = pairRates(sph::PairLoop::Portable, *state, cfg, list);
        for (const sph::PairLoop loop : {sph::PairLoop::Avx2, sph::PairLoop::Avx512}) {
            if (!canRun(loop))
                continue;
            for (const bool rings : {false, true})
                for (const int t : {1, 2, 3, 4}) {
                    sph::chooseRecordRings(rings ? std::optional<std::size_t>(0) : std::nullopt);
                    omp_set_num_threads(t);
                    const sph::Rates r = pairRates(loop, *state, cfg, list);
                    const std::string how =
                        what + ", loop " + std::to_string(static_cast<int>(loop)) +
                        (rings ? ", rings, " : ", one array, ") + std::to_string(t) + " threads";
                    expectSameBits(r.ax, portable.ax, how + ", ax");
                    expectSameBits(r.ay, portable.ay, how + ", ay");
                    expectSameBits(r.drho, portable.drho, how + ", drho");
                }
        }
    }
}

TEST(PairLoops, SameBitsOnEveryListLength) {
    if (!canRun(sph::PairLoop::Avx2))
        GTEST_SKIP() << "this CPU has no AVX2: the portable loop alone runs";
    sph::SolverConfig cfg = sph::defaultSettings().solver;
    cfg.dx = 0.01;
    cfg.physics.c0 = 20.0;
    cfg.physics.wall_model = sph::WallModel::ForceOnly; // no walls: the fluid sums alone
    // Clumps of 1 to 12 particles around random centres (a clump's particles are each other's
    // neighbours, the clumps mostly apart): forward lists of every length from 0 on.
    sph::ParticleSet s;
    std::mt19937 rng(17);
    std::uniform_real_distribution<double> centre(0.0, 1.0), offset(-0.6, 0.6), speed(-0.5, 0.5),
        rho(-4.0, 4.0);
    for (int clump = 0; clump < 400; ++clump) {
        const double cx = centre(rng), cy = centre(rng);
        for (int k = 0; k <= clump % 12; ++k) {
            s.x.push_back(cx + cfg.dx * offset(rng));
            s.y.push_back(cy + cfg.dx * offset(rng));
        }
    }
    s.n_fluid = s.x.size();
    const std::vector<double> x = s.x, y = s.y;
    s.resize(s.n_fluid);
    s.x = x;
    s.y = y;
    for (std::size_t i = 0; i < s.n_fluid; ++i) {
        s.u[i] = speed(rng);
        s.v[i] = speed(rng);
        s.rho[i] = 1000.0 + rho(rng);
    }
    const sph::Bounds box{-0.1, -0.1, 1.1, 1.1};
    {
        const double h = cfg.h();
        sph::NeighbourList list;
        list.build(x.data(), y.data(), s.n_fluid, s.lost.data(), 0, 2.0 * h,
                   sph::kNeighbourSkin * h, box);
        std::vector<std::size_t> by_length(10, 0);
        for (std::size_t i = 0; i < s.n_fluid; ++i)
            if (list.count(i) < by_length.size())
                ++by_length[list.count(i)];
        for (std::size_t n = 0; n < by_length.size(); ++n)
            EXPECT_GT(by_length[n], 5u) << "lists of length " << n;
    }
    for (const auto& [name, c] : variants(cfg))
        compareLoops(s, c, box, x, y, name);
}

namespace {

/// The whole state of `name`'s run to `end` seconds (no relaxation) with `loop`: every fluid
/// particle's position, velocity and density, and the step count.
struct RunEnd {
    std::vector<double> x, y, u, v, rho;
    std::int64_t steps = 0;
};
RunEnd runWith(sph::PairLoop loop, const std::string& name, const std::string& end) {
    AutomaticLoopAfter restore;
    EXPECT_TRUE(sph::choosePairLoop(loop));
    sph::Scene scene =
        sph::loadScene(kCases + name + ".toml",
                       {sph::parseOverride("time.relax=0"), sph::parseOverride("time.end=" + end),
                        sph::parseOverride("output.times=[]")});
    sph::run::Driver driver(scene, std::move(scene.particles));
    driver.run();
    const sph::ParticleSet& p = driver.simulation().particles();
    const std::size_t n = p.n_fluid;
    const auto fluid = [n](const std::vector<double>& a) {
        return std::vector<double>(a.begin(), a.begin() + static_cast<std::ptrdiff_t>(n));
    };
    return {fluid(p.x), fluid(p.y),   fluid(p.u),
            fluid(p.v), fluid(p.rho), driver.simulation().steps()};
}

} // namespace

// The wall terms (the Adami wall pressure's terms in each fluid particle's sums, wall_terms.cpp)
// run their AVX-512 loop where the fluid pairs run theirs, the portable loop otherwise: the same
// operations lane by lane and the sums in the pairs' order, so the same bits. Compared here
// through whole runs, which carry every bit of the wall terms into the next step, with the
// AVX2 fluid loop (the portable wall loop) against the AVX-512 one (the same fluid bits,
// SameBitsOnTheDamBreak): every case's pair of kernel and wall motion, the walls loaded from
// the first step (the water at rest on the floor, against the walls and the paddle).
TEST(PairLoops, WallTermsSameBitsInEveryLoop) {
    if (!canRun(sph::PairLoop::Avx512))
        GTEST_SKIP() << "this CPU has no AVX-512: the portable wall loop alone runs";
    const std::vector<std::pair<std::string, std::string>> runs = {
        {"dam_break", "0.01"},         // cubic spline, walls at rest
        {"standing_wave", "0.01"},     // Wendland, walls at rest
        {"accelerating_tank", "0.01"}, // cubic spline, the whole tank accelerating
        {"wavemaker", "0.02"},         // Wendland, a moving paddle
    };
    for (const auto& [name, end] : runs) {
        const RunEnd portable = runWith(sph::PairLoop::Avx2, name, end);
        const RunEnd avx512 = runWith(sph::PairLoop::Avx512, name, end);
        ASSERT_GT(portable.steps, 20u) << name;
        EXPECT_EQ(avx512.steps, portable.steps) << name;
        expectSameBits(avx512.x, portable.x, name + ", x");
        expectSameBits(avx512.y, portable.y, name + ", y");
        expectSameBits(avx512.u, portable.u, name + ", u");
        expectSameBits(avx512.v, portable.v, name + ", v");
        expectSameBits(avx512.rho, portable.rho, name + ", rho");
    }
}

// The same on one evaluation of the dam break's state at 0.2 s (the surge at the obstacle: every
// wall loaded) with both kernels, after particles near the walls and elsewhere have been lost
// since the evaluator's last lists (every 53rd: the evaluator makes its lists and wall pairs
// again without them; pairs that still hold lost particles are the next test's).
TEST(PairLoops, WallTermsSameBitsWithLostParticles) {
    if (!canRun(sph::PairLoop::Avx512))
        GTEST_SKIP() << "this CPU has no AVX-512: the portable wall loop alone runs";
    const DamBreakState& dam = damBreakAt02();
    for (const sph::KernelType kernel :
         {sph::KernelType::CubicSpline, sph::KernelType::WendlandC2}) {
        sph::SolverConfig cfg = dam.config;
        cfg.physics.kernel = kernel;
        ASSERT_TRUE(sph::activeTerms(cfg.physics).wall_pressure);
        std::vector<sph::Rates> rates;
        for (const sph::PairLoop loop : {sph::PairLoop::Avx2, sph::PairLoop::Avx512}) {
            AutomaticLoopAfter restore;
            ASSERT_TRUE(sph::choosePairLoop(loop));
            sph::ParticleSet s = dam.particles;
            sph::RateEvaluator ev(cfg, s, dam.domain);
            sph::Rates r;
            ev.evaluate(s, r);
            for (std::size_t i = 0; i < s.n_fluid; i += 53)
                s.lost[i] = 1;
            ev.evaluate(s, r);
            rates.push_back(r);
        }
        const std::string what(sph::kernelName(kernel));
        expectSameBits(rates[1].ax, rates[0].ax, what + ", ax");
        expectSameBits(rates[1].ay, rates[0].ay, what + ", ay");
        expectSameBits(rates[1].drho, rates[0].drho, what + ", drho");
    }
}

// The wall pressures' two loops (wallPressures, wall_terms.hpp) on pairs made before particles
// were lost (an evaluator makes its pairs again when the count changes; the loops must leave
// such pairs out whatever made them): the dam break's state at 0.2 s, every 7th fluid particle
// lost after its wall pairs were made, some of them in pairs. Each wall particle's density,
// 1/rho, mass and P/rho^2, and its record, the same bits.
TEST(PairLoops, WallPressuresSameBitsWithParticlesLostAfterThePairs) {
    if (!canRun(sph::PairLoop::Avx512))
        GTEST_SKIP() << "this CPU has no AVX-512: the portable wall loop alone runs";
    const DamBreakState& dam = damBreakAt02();
    for (const sph::KernelType kernel :
         {sph::KernelType::CubicSpline, sph::KernelType::WendlandC2}) {
        sph::SolverConfig cfg = dam.config;
        cfg.physics.kernel = kernel;
        sph::ParticleSet s = dam.particles;
        const std::size_t nf = s.n_fluid;
        const double h = cfg.h();
        sph::NeighbourList list;
        list.build(s.x.data(), s.y.data(), nf, s.lost.data(), 0, 2.0 * h, sph::kNeighbourSkin * h,
                   dam.domain);
        std::vector<std::uint8_t> skip(s.size(), 1);
        for (std::size_t i = nf; i < s.size(); ++i)
            skip[i] = s.lost[i] != 0;
        sph::NeighbourGrid wall_grid;
        wall_grid.build(s.x.data(), s.y.data(), s.size(), skip.data(), 2.0 * h, dam.domain);
        wall_grid.markOccupied();
        sph::RateEvaluator::WallArrays walls;
        sph::wallVolumes(s, cfg, wall_grid, walls);
        sph::WallPairs pairs;
        pairs.build(list, walls.x, walls.y, nf);
        std::size_t lost_in_pairs = 0;
        for (std::size_t i = 0; i < nf; i += 7) {
            s.lost[i] = 1;
            lost_in_pairs += pairs.fluid_start[i + 1] > pairs.fluid_start[i];
        }
        ASSERT_GT(lost_in_pairs, 20u);
        std::vector<double> pressure(nf);
        for (std::size_t i = 0; i < nf; ++i)
            pressure[i] = sph::pressureFromDensity(s.rho[i], cfg.physics);
        std::vector<sph::RateEvaluator::WallArrays> got;
        for (const sph::PairLoop loop : {sph::PairLoop::Avx2, sph::PairLoop::Avx512}) {
            AutomaticLoopAfter restore;
            ASSERT_TRUE(sph::choosePairLoop(loop));
            sph::RateEvaluator::WallArrays w = walls;
            sph::wallPressures(s, cfg, pairs, pressure, w);
            got.push_back(w);
        }
        const std::string what(sph::kernelName(kernel));
        expectSameBits(got[1].rho, got[0].rho, what + ", wall rho");
        expectSameBits(got[1].inv_rho, got[0].inv_rho, what + ", wall 1/rho");
        expectSameBits(got[1].mass, got[0].mass, what + ", wall mass");
        expectSameBits(got[1].p_over_rho2, got[0].p_over_rho2, what + ", wall P/rho^2");
        ASSERT_EQ(got[1].records.size(), walls.x.size());
        for (std::size_t q = 0; q < walls.x.size(); ++q) {
            const auto& r = got[1].records[q];
            ASSERT_EQ(std::bit_cast<std::uint64_t>(r.p_over_rho2),
                      std::bit_cast<std::uint64_t>(got[0].p_over_rho2[q]))
                << what << ", record " << q;
            ASSERT_EQ(r.x, walls.x[q]);
            ASSERT_EQ(r.mass, got[0].mass[q]);
        }
    }
}
