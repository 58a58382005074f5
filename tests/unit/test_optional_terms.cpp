// Optional terms beyond the paper, on an 11 x 11 fluid lattice (no walls, no gravity).
// References: Shepard's filter returns a uniform density exactly and averages a perturbation;
// XSPH's correction vanishes for uniform motion and pulls a particle toward its neighbours'
// mean velocity.
#include "sph/case_settings.hpp"
#include "sph/rates.hpp"
#include "sph/simulation.hpp"

#include <chrono>
#include <numeric>
#include <omp.h>

#include <gtest/gtest.h>

namespace {

constexpr std::size_t kSide = 11, kCentre = 5 * kSide + 5;

sph::ParticleSet lattice(double rho) {
    sph::ParticleSet s;
    s.n_fluid = kSide * kSide;
    s.resize(s.n_fluid);
    for (std::size_t j = 0; j < kSide; ++j)
        for (std::size_t i = 0; i < kSide; ++i) {
            s.x[j * kSide + i] = 0.01 * double(i);
            s.y[j * kSide + i] = 0.01 * double(j);
            s.rho[j * kSide + i] = rho;
        }
    return s;
}

sph::SolverConfig config() {
    sph::SolverConfig c = sph::defaultSettings().solver;
    c.physics.gravity = 0;
    c.physics.c0 = 10;
    return c;
}

TEST(Shepard, UniformDensityIsKeptAndAPeakIsSpread) {
    auto cfg = config();
    auto s = lattice(1000.0);
    sph::RateEvaluator ev(cfg, s, {-0.1, -0.1, 0.2, 0.2});
    sph::Rates r;
    ev.evaluate(s, r); // builds the neighbour list
    ev.shepard(s);
    EXPECT_NEAR(s.rho[kCentre], 1000.0, 1e-9);
    s.rho[kCentre] = 1010.0;
    ev.shepard(s);
    EXPECT_GT(s.rho[kCentre], 1000.0);
    EXPECT_LT(s.rho[kCentre], 1010.0);
    EXPECT_GT(s.rho[kCentre + 1], 1000.0); // the neighbour took some of it
}

TEST(Xsph, ZeroForUniformMotionAndTowardTheNeighboursOtherwise) {
    auto cfg = config();
    cfg.physics.xsph = 0.5;
    auto s = lattice(1000.0);
    for (std::size_t i = 0; i < s.n_fluid; ++i)
        s.u[i] = 1.0;
    sph::RateEvaluator ev(cfg, s, {-0.1, -0.1, 0.2, 0.2});
    sph::Rates r;
    ev.evaluate(s, r);
    ASSERT_EQ(r.xu.size(), s.n_fluid);
    EXPECT_NEAR(r.xu[kCentre], 0.0, 1e-12);
    for (std::size_t i = 0; i < s.n_fluid; ++i)
        s.u[i] = i == kCentre ? 1.0 : 0.0;
    ev.evaluate(s, r);
    // The centre moves slower than its own velocity: correction between -u and 0.
    EXPECT_LT(r.xu[kCentre], 0.0);
    EXPECT_GT(r.xu[kCentre], -1.0);
    EXPECT_GT(r.xu[kCentre + 1], 0.0); // and its neighbour is dragged along
}

// A particle that has left the flow gets zero rates, also from a Rates that held its earlier
// ones (the evaluator writes every entry rather than clearing the arrays first), and its
// neighbours no longer see it.
TEST(LostParticles, GetZeroRatesFromAReusedRates) {
    auto cfg = config();
    cfg.physics.xsph = 0.5;
    cfg.physics.energy = true;
    cfg.physics.gravity = 9.81;
    auto s = lattice(1000.0);
    for (std::size_t i = 0; i < s.n_fluid; ++i) {
        s.rho[i] = 1000.0 + 0.1 * double(i % 7);
        s.u[i] = i == kCentre ? 1.0 : 0.0;
    }
    sph::RateEvaluator ev(cfg, s, {-0.1, -0.1, 0.2, 0.2});
    sph::Rates r;
    ev.evaluate(s, r);
    ASSERT_NE(r.ax[kCentre], 0.0);
    ASSERT_NE(r.drho[kCentre + 1], 0.0);
    const double drho_next = r.drho[kCentre + 1];
    s.lost[kCentre] = 1;
    ev.evaluate(s, r);
    for (const auto* a : {&r.ax, &r.ay, &r.drho, &r.de, &r.xu, &r.xv}) {
        ASSERT_EQ(a->size(), s.n_fluid);
        EXPECT_EQ((*a)[kCentre], 0.0);
    }
    EXPECT_NE(r.drho[kCentre + 1], drho_next); // the moving centre no longer compresses it
}

TEST(Xsph, OffMeansNoCorrectionArrays) {
    auto cfg = config();
    auto s = lattice(1000.0);
    sph::RateEvaluator ev(cfg, s, {-0.1, -0.1, 0.2, 0.2});
    sph::Rates r;
    ev.evaluate(s, r);
    EXPECT_TRUE(r.xu.empty());
}

TEST(PhaseTimes, EveryPhaseIsTimedOnceAndShepardOnlyWhenOn) {
    // Each phase has its own scoped timer and none is derived from another, so the phases sum
    // to at most the wall time of the steps; Shepard and shifting are timed only when they run.
    for (const int interval : {0, 5}) {
        auto cfg = config();
        cfg.physics.shepard_interval = interval;
        sph::Simulation sim(cfg, lattice(1000.0), {-0.1, -0.1, 0.2, 0.2});
        const sph::PhaseTimes before = sim.phaseTimes();
        const auto t0 = std::chrono::steady_clock::now();
        for (int k = 0; k < 10; ++k)
            sim.step();
        const double wall =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        const auto& after = sim.phaseTimes().seconds;
        double sum = 0;
        for (int p = 0; p < sph::PhaseTimes::Count; ++p) {
            const double spent = after[p] - before.seconds[p];
            sum += spent;
            if (p == sph::PhaseTimes::Shepard)
                EXPECT_EQ(spent > 0.0, interval > 0) << sph::PhaseTimes::names[p];
            else if (p == sph::PhaseTimes::Shifting) // off here; timed when on: test_shifting
                EXPECT_EQ(spent, 0.0) << sph::PhaseTimes::names[p];
            else
                EXPECT_GT(spent, 0.0) << sph::PhaseTimes::names[p];
        }
        EXPECT_LE(sum, wall);
        EXPECT_EQ(sim.terms().shepard, interval > 0);
    }
}

// A phase's thread wait is, for each team of its threads, the time from a thread's finish to the
// last one's: none with one thread; with two, more than none in the fluid pair loop (always
// shared; both threads finishing in the same nanosecond in each of 10 steps is not to be
// expected) and at most the phase's own time for each thread but the last to finish.
TEST(PhaseTimes, ThreadWaitIsWithinThePhasesTime) {
    const int threads0 = omp_get_max_threads();
    for (const int threads : {1, 2}) {
        omp_set_num_threads(threads);
        sph::Simulation sim(config(), lattice(1000.0), {-0.1, -0.1, 0.2, 0.2});
        for (int k = 0; k < 10; ++k)
            sim.step();
        const sph::PhaseTimes& t = sim.phaseTimes();
        for (int p = 0; p < sph::PhaseTimes::Count; ++p) {
            if (threads == 1) {
                EXPECT_EQ(t.wait[p], 0.0) << sph::PhaseTimes::names[p];
            }
            EXPECT_GE(t.wait[p], 0.0) << sph::PhaseTimes::names[p];
            EXPECT_LE(t.wait[p], (threads - 1) * t.seconds[p]) << sph::PhaseTimes::names[p];
        }
        if (threads == 2) {
            EXPECT_GT(t.wait[sph::PhaseTimes::FluidForces], 0.0);
        }
    }
    omp_set_num_threads(threads0);
}

} // namespace
