// Wall terms of physics.wall_model = "adami" (Adami, Hu & Adams 2012), physics.hpp: the wall
// pressure extrapolated from the fluid, the wall particle's volume, and the wall's share of the
// pressure sum, by hand value and by the symmetry and completeness they exist for.
#include "sph/kernel.hpp"
#include "sph/physics.hpp"

#include <cmath>
#include <gtest/gtest.h>

namespace {

TEST(WallPressureSummand, HandValueAddsTheHydrostaticHead) {
    // Wall particle 0.02 m below a fluid particle at p = 1000 Pa, rho = 1001 kg/m^3, W = 2000:
    // (1000 + 1001 * 9.81 * 0.02) * 2000 = (1000 + 196.3962) * 2000.
    EXPECT_NEAR(sph::wallPressureSummand(1000.0, 1001.0, 9.81, -0.02, 2000.0), 1196.3962 * 2000.0,
                1e-6);
    // Level with the fluid: the fluid's pressure; above it: less.
    EXPECT_DOUBLE_EQ(sph::wallPressureSummand(1000.0, 1001.0, 9.81, 0.0, 3.0), 3000.0);
    EXPECT_LT(sph::wallPressureSummand(1000.0, 1001.0, 9.81, 0.02, 1.0), 1000.0);
}

TEST(WallPressure, WeightedMeanClampedAtZeroAndZeroWithoutFluid) {
    EXPECT_DOUBLE_EQ(sph::wallPressure(3000.0, 2.0), 1500.0);
    EXPECT_DOUBLE_EQ(sph::wallPressure(-3000.0, 2.0), 0.0); // a wall never pulls
    EXPECT_DOUBLE_EQ(sph::wallPressure(0.0, 0.0), 0.0);
}

TEST(WallPressure, ReproducesAHydrostaticFieldBelowTheFluid) {
    // Fluid in hydrostatic balance p = rho0 g (H - y) above a wall particle at y = -0.005: the
    // extrapolation gives the hydrostatic pressure at the wall particle (linearised, rho = rho0).
    const sph::CubicSplineKernel k(0.013);
    const double rho0 = 1000, g = 9.81, H = 0.5, yw = -0.005;
    double num = 0, den = 0;
    for (int ix = -5; ix <= 5; ++ix)
        for (int iy = 0; iy < 5; ++iy) {
            const double x = 0.01 * ix, y = 0.005 + 0.01 * iy;
            const double r = std::hypot(x, yw - y);
            if (r >= k.support())
                continue;
            const double W = k.W(r);
            num += sph::wallPressureSummand(rho0 * g * (H - y), rho0, g, yw - y, W);
            den += W;
        }
    EXPECT_NEAR(sph::wallPressure(num, den), rho0 * g * (H - yw), 1e-9);
}

TEST(WallVolume, LayerForALineInverseNumberDensityWhereDenser) {
    // A line at spacing 0.005 behind dx = 0.01 fluid stands for a layer: 5e-5 m^2, unless the
    // wall particles around it are denser than 1 / 5e-5 = 20 000 1/m^2 (a filled body, corners).
    EXPECT_DOUBLE_EQ(sph::wallVolume(0.01, 0.005, 1.0e4), 5e-5);
    EXPECT_DOUBLE_EQ(sph::wallVolume(0.01, 0.005, 4.0e4), 2.5e-5);
    EXPECT_DOUBLE_EQ(sph::wallVolume(0.01, 0.005, 0.0), 5e-5);
}

TEST(WallVolume, ALineCompletesTheFirstFluidColumnsKernel) {
    // Fluid lattice dx = 0.01 m at x = 0.005, 0.015, ... (face at x = 0), wall line at
    // x = -0.005 with spacing dx/2, h = 1.3 dx: the particle at x = 0.005 sees 80 % of a kernel
    // from the fluid; the wall line's particles with their wallVolume bring it to 99 %, and
    // cancel most of the one-sided kernel gradient that pulls it into the wall.
    const double dx = 0.01, s = 0.005;
    const sph::CubicSplineKernel k(1.3 * dx);
    const double xi = 0.005, yi = 0;
    double shep_f = dx * dx * k.W(0), gx_f = 0, shep_w = 0, gx_w = 0;
    for (int ix = 0; ix < 6; ++ix)
        for (int iy = -6; iy <= 6; ++iy) {
            const double dxp = xi - (0.005 + dx * ix), dyp = yi - dx * iy;
            const double r = std::hypot(dxp, dyp);
            if (r == 0 || r >= k.support())
                continue;
            shep_f += dx * dx * k.W(r);
            gx_f += dx * dx * sph::kernelGradientFactor(k, r) * dxp;
        }
    for (int iy = -12; iy <= 12; ++iy) {
        const double yw = s * iy;
        // number density of the line around this wall particle
        double nd = 0;
        for (int jy = -12; jy <= 12; ++jy)
            if (std::abs(s * (jy - iy)) < k.support())
                nd += k.W(std::abs(s * (jy - iy)));
        const double V = sph::wallVolume(dx, s, nd);
        EXPECT_DOUBLE_EQ(V, dx * s);
        const double dxp = xi + 0.005, dyp = yi - yw, r = std::hypot(dxp, dyp);
        if (r >= k.support())
            continue;
        shep_w += V * k.W(r);
        gx_w += V * sph::kernelGradientFactor(k, r) * dxp;
    }
    EXPECT_NEAR(shep_f, 0.76, 0.02);
    EXPECT_NEAR(shep_f + shep_w, 1.0, 0.015);
    EXPECT_GT(gx_f, 0);                            // the fluid-only sum is one-sided
    EXPECT_LT(std::abs(gx_f + gx_w), 0.15 * gx_f); // the wall cancels 85 % or more of it
}

TEST(WallMomentum, ForceOnTheWallIsMinusTheForceOnTheFluid) {
    // The wall's share uses momentumPair with the pair's masses: m_w a_i = -m_i a_w.
    const sph::FluidPair iw{.dx = 0.004,
                            .dy = 0.008,
                            .r2 = 8e-5,
                            .F = -1.5e6,
                            .du = 0.1,
                            .dv = -0.2,
                            .rho_i = 1001,
                            .rho_j = 1003,
                            .inv_rho_j = 1.0 / 1003};
    const sph::FluidPair wi{.dx = -0.004,
                            .dy = -0.008,
                            .r2 = 8e-5,
                            .F = -1.5e6,
                            .du = -0.1,
                            .dv = 0.2,
                            .rho_i = 1003,
                            .rho_j = 1001,
                            .inv_rho_j = 1.0 / 1001};
    const double pi = sph::pressureOverDensity2(2000, 1001),
                 pw = sph::pressureOverDensity2(2500, 1003);
    const double mi = 0.1, mw = 1003 * 5e-5;
    const Eigen::Vector2d on_i = mw * sph::momentumPair(iw, sph::pressurePair(pi, pw));
    const Eigen::Vector2d on_w = mi * sph::momentumPair(wi, sph::pressurePair(pw, pi));
    EXPECT_NEAR((mi * on_i + mw * on_w).norm(), 0.0, 1e-12);
    // Positive pressures push the fluid particle away from the wall particle (along r_iw).
    EXPECT_GT(on_i.dot(Eigen::Vector2d(iw.dx, iw.dy)), 0.0);
    // Hand value: -(pi + pw) F r_iw mw.
    EXPECT_NEAR(on_i.y(), -(pi + pw) * -1.5e6 * 0.008 * mw, 1e-12);
}

} // namespace
