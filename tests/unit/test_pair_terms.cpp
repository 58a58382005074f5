// Fluid pair terms of physics.hpp, one pair at a time: a value worked out by hand from the
// closed-form expression for one pair, and the symmetry the physics demands when i and j swap
// roles. References are named per test: Tang & Mao (2001) eqs. (1)-(4), (8); Monaghan (1992)
// for the artificial viscosity, Monaghan (1989) for XSPH, Molteni & Colagrossi (2009) for
// density diffusion with the hydrostatic part removed (Antuono et al.).
#include "sph/case_settings.hpp"
#include "sph/physics.hpp"

#include <cmath>
#include <gtest/gtest.h>
#include <numbers>

namespace {

/// A pair with r_ij = (dx, dy) (m), u_ij = (du, dv) (m/s). F is set, not derived from a
/// kernel, so that each value below is a product of round numbers: F = -2e6 1/m^4 (W' < 0
/// inside the support).
sph::FluidPair makePair(double dx, double dy, double du, double dv, double rho_i, double rho_j) {
    return {.dx = dx,
            .dy = dy,
            .r2 = dx * dx + dy * dy,
            .F = -2e6,
            .du = du,
            .dv = dv,
            .rho_i = rho_i,
            .rho_j = rho_j,
            .inv_rho_j = 1.0 / rho_j};
}

/// Particle i at (0.01, 0.005) m, j at the origin; i moves at -1 m/s in x, j at rest: an
/// approaching pair (u_ij . r_ij = -0.01 m^2/s).
sph::FluidPair approachingPair(double rho_i = 1000.0, double rho_j = 1000.0) {
    return makePair(0.01, 0.005, -1.0, 0.0, rho_i, rho_j);
}

/// The same pair seen from j: r_ji = -r_ij, u_ji = -u_ij, densities exchanged.
sph::FluidPair swapped(const sph::FluidPair& p) {
    return sph::reversedPair(p, 1.0 / p.rho_i);
}

TEST(KernelGradientFactor, IsTheDerivativeOfEquation4OverR) {
    // Eq. (4) with sigma = 10/(7 pi h^2): at q = 1, dW/dr = sigma/h (-3 + 9/4) = -3 sigma/(4h),
    // so F = dW/dr / r = -3 sigma / (4 h^2).
    const double h = 0.013;
    const sph::CubicSplineKernel k(h);
    const double sigma = 10.0 / (7.0 * std::numbers::pi * h * h);
    EXPECT_NEAR(sph::kernelGradientFactor(k, h), -0.75 * sigma / (h * h), 1e-9 * sigma / (h * h));
    // Coinciding particles have no direction: no gradient, no force.
    EXPECT_EQ(sph::kernelGradientFactor(k, 0.0), 0.0);
}

TEST(ContinuityPair, HandValueAndCompressionRaisesDensity) {
    // Eq. (1): u_ij . grad_i W_ij / rho_j = (-1 * 0.01 + 0 * 0.005) * (-2e6) / 1000 = 20 m/(kg s).
    const auto p = approachingPair();
    EXPECT_DOUBLE_EQ(p.uDotGradW(), 2e4);
    EXPECT_DOUBLE_EQ(sph::continuityPair(p), 20.0);
    EXPECT_GT(sph::continuityPair(p), 0.0); // approaching: density rises
}

TEST(ContinuityPair, SameForBothParticlesOfAPair) {
    // Swapping i and j flips both r_ij and u_ij, so u_ij . grad_i W_ij is unchanged: with equal
    // densities both particles see the same rate, with the same sign (both compress).
    const auto p = approachingPair();
    EXPECT_EQ(sph::continuityPair(swapped(p)), sph::continuityPair(p));
    // Unequal densities: each summand divides by the other particle's density.
    const auto q = approachingPair(1000.0, 1250.0);
    EXPECT_DOUBLE_EQ(sph::continuityPair(q), 2e4 / 1250.0);
    EXPECT_DOUBLE_EQ(sph::continuityPair(swapped(q)), 2e4 / 1000.0);
}

TEST(PressurePair, HandValueAndSymmetry) {
    // Eq. (8): P_i/rho_i^2 + P_j/rho_j^2 = 400/1000^2 + 900/1000^2 = 1.3e-3 m^5/(kg s^2).
    const double ai = sph::pressureOverDensity2(400.0, 1000.0);
    const double aj = sph::pressureOverDensity2(900.0, 1000.0);
    EXPECT_DOUBLE_EQ(ai, 4e-4);
    EXPECT_DOUBLE_EQ(sph::pressurePair(ai, aj), 1.3e-3);
    EXPECT_EQ(sph::pressurePair(ai, aj), sph::pressurePair(aj, ai));
}

TEST(MomentumPair, HandValueIsRepulsiveForPositivePressure) {
    // Eq. (2)/(8): -coef grad_i W_ij = -coef F r_ij = -1.3e-3 * (-2e6) * (0.01, 0.005)
    // = (26, 13) m^2/(kg s^2): i is pushed away from j, along r_ij.
    const auto a = sph::momentumPair(approachingPair(), 1.3e-3);
    EXPECT_DOUBLE_EQ(a.x(), 26.0);
    EXPECT_DOUBLE_EQ(a.y(), 13.0);
}

TEST(MomentumPair, ForceOnJFromIIsMinusForceOnIFromJ) {
    // Newton's third law for equal masses (Tang & Mao eq. 8 is symmetric in i and j): with the
    // symmetric coefficient (pressure plus viscosity) the pair terms cancel exactly.
    const auto p = approachingPair(1000.0, 1010.0);
    const double a_i = sph::pressureOverDensity2(400.0, 1000.0);
    const double a_j = sph::pressureOverDensity2(900.0, 1010.0);
    const double coef_ij =
        sph::pressurePair(a_i, a_j) + sph::artificialViscosity(p, 0.013, 20.0, 0.1, 0.2);
    const double coef_ji =
        sph::pressurePair(a_j, a_i) + sph::artificialViscosity(swapped(p), 0.013, 20.0, 0.1, 0.2);
    EXPECT_GT(coef_ij, sph::pressurePair(a_i, a_j)); // the viscosity is on for this pair
    EXPECT_EQ(coef_ij, coef_ji);
    const Eigen::Vector2d on_i = sph::momentumPair(p, coef_ij);
    const Eigen::Vector2d on_j = sph::momentumPair(swapped(p), coef_ji);
    EXPECT_EQ(on_i.x(), -on_j.x());
    EXPECT_EQ(on_i.y(), -on_j.y());
}

TEST(ArtificialViscosity, PairHandValueSymmetricAndZeroWhenSeparating) {
    // Monaghan (1992): h = 0.013 m, c = 20 m/s, alpha = 0.1, beta = 0, pair along x at 0.01 m
    // approaching at 1 m/s: mu = h vr / (r^2 + 0.01 h^2) = -1.3e-4 / 1.0169e-4 = -1.27840 m/s,
    // Pi = -alpha c mu / rho_bar = 2.55679e-3 m^5/(kg s^2).
    const auto p = makePair(0.01, 0.0, -1.0, 0.0, 1000.0, 1000.0);
    EXPECT_NEAR(sph::artificialViscosity(p, 0.013, 20.0, 0.1, 0.0), 2.5567902448618e-3, 1e-15);
    EXPECT_EQ(sph::artificialViscosity(swapped(p), 0.013, 20.0, 0.1, 0.0),
              sph::artificialViscosity(p, 0.013, 20.0, 0.1, 0.0));
    // Separating pair (u_ij . r_ij > 0) and a pair moving side by side (= 0): no viscosity.
    auto sep = p;
    sep.du = +1.0;
    EXPECT_EQ(sph::artificialViscosity(sep, 0.013, 20.0, 0.1, 0.2), 0.0);
    auto shear = p;
    shear.du = 0.0;
    shear.dv = 1.0;
    EXPECT_EQ(sph::artificialViscosity(shear, 0.013, 20.0, 0.1, 0.2), 0.0);
}

TEST(EnergyPair, ViscousHeatingHandValueSymmetricAndZeroWhenSeparating) {
    // Eq. (3), viscous part: Pi_ij u_ij . grad_i W_ij / 2 = 2.5e-3 * 2e4 / 2 = 25 m^3/(kg s^3),
    // positive: viscosity only heats. Both particles get the same share.
    const auto p = approachingPair();
    EXPECT_DOUBLE_EQ(sph::energyPair(p, 2.5e-3), 25.0);
    EXPECT_EQ(sph::energyPair(swapped(p), 2.5e-3), sph::energyPair(p, 2.5e-3));
    auto sep = p;
    sep.du = +1.0;
    EXPECT_EQ(sph::energyPair(sep, sph::artificialViscosity(sep, 0.013, 20.0, 0.1, 0.2)), 0.0);
}

TEST(DensityDiffusionPair, HandValueAndExchangeBetweenThePair) {
    // Molteni & Colagrossi (2009): -2 (rho_j - rho_i) F / rho_j, level pair (dy = 0):
    // -2 * (1001 - 1000) * (-2e6) / 1001 = 3996.004 1/m^4: the lighter particle gains density.
    const auto p = makePair(0.01, 0.0, -1.0, 0.0, 1000.0, 1001.0);
    const double on_i = sph::densityDiffusionPair(p, 0.0);
    EXPECT_DOUBLE_EQ(on_i, 4e6 / 1001.0);
    // The denser one loses it; weighted by the particle volumes m / rho the two rates cancel,
    // so diffusion moves density between particles without creating any.
    const double on_j = sph::densityDiffusionPair(swapped(p), 0.0);
    EXPECT_LT(on_j, 0.0);
    EXPECT_NEAR(on_i / p.rho_i, -on_j / p.rho_j, 1e-15 * std::abs(on_i / p.rho_i));
}

TEST(DensityDiffusionPair, ZeroForTheHydrostaticDensityDifference) {
    // Hydrostatic part removed (Antuono et al.): with rho0 = 1000 kg/m^3, g = 10 m/s^2,
    // c0 = 10 m/s the hydrostatic gradient is rho0 g / c0^2 = 100 kg/m^4; j sits 2^-7 m above
    // i and is lighter by 100 * 2^-7 = 0.78125 kg/m^3, the hydrostatic difference: no diffusion
    // (all numbers exact in binary, so exactly zero), from either side.
    sph::PhysicsParams ph = sph::defaultSettings().solver.physics;
    ph.rho0 = 1000.0;
    ph.gravity = 10.0;
    ph.c0 = 10.0;
    const double G = sph::hydrostaticDensityGradient(ph);
    EXPECT_EQ(G, 100.0);
    const auto p = makePair(0.0, -0.0078125, 0.0, -1.0, 1000.78125, 1000.0); // dy = y_i - y_j
    EXPECT_EQ(sph::densityDiffusionPair(p, G), 0.0);
    EXPECT_EQ(sph::densityDiffusionPair(swapped(p), G), 0.0);
    // Plain delta-SPH (delta_hydrostatic off) diffuses the same pair toward uniform density.
    ph.delta_hydrostatic = false;
    EXPECT_EQ(sph::hydrostaticDensityGradient(ph), 0.0);
    EXPECT_LT(sph::densityDiffusionPair(p, 0.0), 0.0); // -2 (-0.78125)(-2e6)/1000 = -3125
    EXPECT_DOUBLE_EQ(sph::densityDiffusionPair(p, 0.0), -3125.0);
}

TEST(XsphPair, HandValueAntisymmetricAndZeroForUniformMotion) {
    // Monaghan (1989): (u_j - u_i) W_ij / rho_bar = (1, 0) * 1000 / 1000 = (1, 0) m^2/(kg s):
    // i is pulled toward its neighbour's velocity.
    const auto p = approachingPair();
    const Eigen::Vector2d c = sph::xsphPair(p, 1000.0);
    EXPECT_DOUBLE_EQ(c.x(), 1.0);
    EXPECT_EQ(c.y(), 0.0);
    // Equal and opposite for the pair (equal masses): XSPH conserves momentum.
    const Eigen::Vector2d cj = sph::xsphPair(swapped(p), 1000.0);
    EXPECT_EQ(cj.x(), -c.x());
    EXPECT_EQ(cj.y(), -c.y());
    auto uniform = p;
    uniform.du = uniform.dv = 0.0;
    EXPECT_EQ(sph::xsphPair(uniform, 1000.0).norm(), 0.0);
}

TEST(ActiveTerms, FollowTheSettings) {
    // The defaults: alpha 0.1, delta 0.1, energy, XSPH and Shepard off.
    sph::PhysicsParams ph = sph::defaultSettings().solver.physics;
    auto t = sph::activeTerms(ph);
    EXPECT_TRUE(t.viscosity);
    EXPECT_TRUE(t.diffusion);
    EXPECT_FALSE(t.energy);
    EXPECT_FALSE(t.xsph);
    EXPECT_FALSE(t.shepard);
    ph.alpha = 0.0;
    ph.beta = 0.1; // the quadratic term alone still needs the viscosity
    ph.delta = 0.0;
    ph.energy = true;
    ph.xsph = 0.5;
    ph.shepard_interval = 20;
    t = sph::activeTerms(ph);
    EXPECT_TRUE(t.viscosity);
    EXPECT_FALSE(t.diffusion);
    EXPECT_TRUE(t.energy);
    EXPECT_TRUE(t.xsph);
    EXPECT_TRUE(t.shepard);
    ph.beta = 0.0;
    EXPECT_FALSE(sph::activeTerms(ph).viscosity);
}

} // namespace
