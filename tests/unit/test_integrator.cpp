// Integrator order on a simple ODE (reference: the exact solution of a harmonic oscillator).
// One "particle" with a = -x (per axis) and drho/dt = u, so x = cos t, u = -sin t, rho = cos t
// from x(0) = 1, rho(0) = 1. Halving dt must cut the error by ~4 for a second-order scheme.
#include "sph/integrator.hpp"

#include <cmath>
#include <gtest/gtest.h>

namespace {

sph::ParticleSet oneParticle() {
    sph::ParticleSet s;
    s.n_fluid = 1;
    s.resize(1);
    s.x[0] = 1.0;
    s.y[0] = 0.5;
    s.rho[0] = 1.0;
    return s;
}

void oscillator(const sph::ParticleSet& s, sph::Rates& r) {
    r.resize(1, false, true);
    r.ax[0] = -s.x[0];
    r.ay[0] = -s.y[0];
    r.drho[0] = s.u[0];
    r.de[0] = 0;
}

double errorAt(sph::IntegratorType type, int steps, double T) {
    sph::ParticleSet s = oneParticle();
    sph::Rates r;
    oscillator(s, r);
    sph::IntegratorScratch scratch;
    const double dt = T / steps;
    for (int k = 0; k < steps; ++k)
        sph::integratorStep(type, s, r, dt, oscillator, sph::ActiveTerms{}, scratch);
    const double ex = std::abs(s.x[0] - std::cos(T));
    const double ey = std::abs(s.y[0] - 0.5 * std::cos(T));
    const double eu = std::abs(s.u[0] + std::sin(T));
    const double erho = std::abs(s.rho[0] - std::cos(T));
    return std::max({ex, ey, eu, erho});
}

class IntegratorOrder : public ::testing::TestWithParam<sph::IntegratorType> {};

TEST_P(IntegratorOrder, IsSecondOrder) {
    // Observed order log2(e(dt)/e(dt/2)) over two refinements; 1.8..2.2 allows the higher-order
    // remainder at these step sizes (dt = 0.05 .. 0.0125) while rejecting first order.
    const double T = 2.0;
    const double e1 = errorAt(GetParam(), 40, T), e2 = errorAt(GetParam(), 80, T),
                 e3 = errorAt(GetParam(), 160, T);
    const double p1 = std::log2(e1 / e2), p2 = std::log2(e2 / e3);
    EXPECT_GT(p1, 1.8);
    EXPECT_LT(p1, 2.2);
    EXPECT_GT(p2, 1.8);
    EXPECT_LT(p2, 2.2);
    EXPECT_LT(e3, 1e-3);
}

TEST_P(IntegratorOrder, ForwardThenBackwardReturnsToStart) {
    // Time-reversibility check: integrate to T and back with -dt (SPH-EXA-style position test).
    // Leapfrog is time-symmetric for velocity-independent forces (exact up to round-off); the
    // midpoint predictor-corrector returns to O(dt^3) per step: bound 1e-6 at dt = 0.01.
    sph::ParticleSet s = oneParticle();
    sph::Rates r;
    oscillator(s, r);
    sph::IntegratorScratch scratch;
    for (int k = 0; k < 100; ++k)
        sph::integratorStep(GetParam(), s, r, 0.01, oscillator, sph::ActiveTerms{}, scratch);
    for (int k = 0; k < 100; ++k)
        sph::integratorStep(GetParam(), s, r, -0.01, oscillator, sph::ActiveTerms{}, scratch);
    EXPECT_NEAR(s.x[0], 1.0, 1e-6);
    EXPECT_NEAR(s.u[0], 0.0, 1e-6);
}

TEST_P(IntegratorOrder, XsphFollowsTheFlagNotTheArrays) {
    // Reference: x' = x + dt (u + xu) for a = 0 and a constant XSPH correction xu, in both
    // schemes (leapfrog drift with u½ = u; predictor-corrector dt (u + u')/2 + dt xu). The
    // correction arrays are filled either way; only ActiveTerms::xsph decides.
    const sph::RateFunction drift = [](const sph::ParticleSet&, sph::Rates& r) {
        r.resize(1, true, false);
        r.xu[0] = 0.5;
        r.xv[0] = -0.25;
    };
    for (const bool on : {true, false}) {
        sph::ParticleSet s = oneParticle();
        s.u[0] = 1.0;
        sph::Rates r;
        drift(s, r);
        sph::IntegratorScratch scratch;
        sph::integratorStep(GetParam(), s, r, 0.125, drift, sph::ActiveTerms{.xsph = on}, scratch);
        EXPECT_DOUBLE_EQ(s.x[0], 1.0 + 0.125 * (1.0 + (on ? 0.5 : 0.0)));
        EXPECT_DOUBLE_EQ(s.y[0], 0.5 + 0.125 * (on ? -0.25 : 0.0));
        EXPECT_EQ(s.u[0], 1.0); // the correction moves positions only
    }
}

INSTANTIATE_TEST_SUITE_P(Both, IntegratorOrder,
                         ::testing::Values(sph::IntegratorType::PredictorCorrector,
                                           sph::IntegratorType::Leapfrog));

} // namespace
