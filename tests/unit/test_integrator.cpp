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
    r.resize(1);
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
        sph::integratorStep(type, s, r, dt, oscillator, false, scratch);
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
        sph::integratorStep(GetParam(), s, r, 0.01, oscillator, false, scratch);
    for (int k = 0; k < 100; ++k)
        sph::integratorStep(GetParam(), s, r, -0.01, oscillator, false, scratch);
    EXPECT_NEAR(s.x[0], 1.0, 1e-6);
    EXPECT_NEAR(s.u[0], 0.0, 1e-6);
}

INSTANTIATE_TEST_SUITE_P(Both, IntegratorOrder,
                         ::testing::Values(sph::IntegratorType::PredictorCorrector,
                                           sph::IntegratorType::Leapfrog));

} // namespace
