// Wall terms of physics.wall_model = "adami" (Adami, Hu & Adams 2012), physics.hpp: the wall
// pressure extrapolated from the fluid, the wall particle's volume, and the wall's share of the
// pressure sum, by hand value and by the symmetry and completeness they exist for; and the rate
// evaluator's wall sums against the O(N^2) definition.
#include "sph/case_settings.hpp"
#include "sph/kernel.hpp"
#include "sph/physics.hpp"
#include "sph/rates.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <gtest/gtest.h>
#include <random>
#include <vector>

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

// The wall pressures' pair loop takes the kernel's value from kernelValueBranchFree, which must
// be Kernel::W bit for bit (the sums are to be those of W): every r on a fine grid across the
// support and beyond it, and r = h (the spline's knot) and r = 2h (the support's edge) with the
// doubles next to them. Exact equality: the same operations in the same order.
template <class Kernel> void expectBranchFreeValueIsW(double h) {
    const Kernel k(h);
    std::vector<double> rs;
    for (int n = 0; n <= 30000; ++n)
        rs.push_back(2.5 * h * n / 30000.0);
    for (const double edge : {h, Kernel::kSupport * h}) {
        rs.push_back(std::nextafter(edge, 0.0));
        rs.push_back(edge);
        rs.push_back(std::nextafter(edge, 2.0 * edge));
    }
    for (const double r : rs)
        ASSERT_EQ(std::bit_cast<std::uint64_t>(sph::kernelValueBranchFree(k, r)),
                  std::bit_cast<std::uint64_t>(k.W(r)))
            << "r = " << r << ", h = " << h;
}

TEST(KernelValueBranchFree, IsTheKernelsValueBitForBit) {
    for (const double h : {0.013, 0.0065, 1.0, 3.7e-4}) {
        expectBranchFreeValueIsW<sph::CubicSplineKernel>(h);
        expectBranchFreeValueIsW<sph::WendlandC2Kernel>(h);
    }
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

// The evaluator walks each wall particle's fluid pairs, and each fluid particle's wall pairs,
// from lists made at the fluid neighbour list's build. Reference: every fluid-wall pair within
// the support, summed directly from the pair terms (the wall pressure, its density and volume,
// then momentumPair and continuityPair with the wall's mass), at the build and again after the
// fluid has moved without a rebuild (up to a fifth of the skin: the lists must still hold every
// pair that came within the support). The wall's share is the adami evaluator's rates minus the
// force_only one's, whose fluid sums are the same. Tolerance 1e-9 of the largest share: only
// the order of the additions differs.
TEST(WallPairs, EvaluatorSumsAreTheDirectSumsAsTheFluidMoves) {
    sph::SolverConfig cfg = sph::defaultSettings().solver;
    cfg.dx = 0.01;
    cfg.boundary_spacing = 0.005;
    const double h = cfg.h(), support = 2.0 * h;
    sph::ParticleSet s;
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> jitter(-0.1 * cfg.dx, 0.1 * cfg.dx);
    std::vector<std::pair<double, double>> fluid, wall;
    for (int j = 0; j < 8; ++j)
        for (int i = 0; i < 20; ++i)
            fluid.emplace_back(0.005 + 0.01 * i + jitter(rng), 0.005 + 0.01 * j + jitter(rng));
    for (int k = 0; k < 60; ++k) // the floor, and a wall at x = 0 up to y = 0.15
        wall.emplace_back(-0.05 + 0.005 * k, 0.0);
    for (int k = 1; k < 30; ++k)
        wall.emplace_back(0.0, 0.005 * k);
    s.n_fluid = fluid.size();
    s.resize(fluid.size() + wall.size());
    std::uniform_real_distribution<double> drho(0.0, 2.0);
    for (std::size_t i = 0; i < s.size(); ++i) {
        const auto& p = i < s.n_fluid ? fluid[i] : wall[i - s.n_fluid];
        s.x[i] = p.first;
        s.y[i] = p.second;
        s.rho[i] = 1000.0 + (i < s.n_fluid ? drho(rng) : 0.0);
        s.u[i] = i < s.n_fluid ? 0.1 * jitter(rng) / cfg.dx : 0.0;
        s.kind[i] = i < s.n_fluid ? sph::ParticleKind::Fluid : sph::ParticleKind::Boundary;
    }
    const sph::Bounds box{-0.1, -0.1, 0.4, 0.3};
    sph::SolverConfig force_cfg = cfg;
    force_cfg.physics.wall_model = sph::WallModel::ForceOnly;
    cfg.physics.wall_model = sph::WallModel::Adami;
    sph::RateEvaluator adami(cfg, s, box), force_only(force_cfg, s, box);
    const sph::CubicSplineKernel k(h);
    const sph::PhysicsParams& ph = cfg.physics;
    std::uniform_real_distribution<double> step(-0.1 * sph::kNeighbourSkin * h,
                                                0.1 * sph::kNeighbourSkin * h);
    for (int pass = 0; pass < 2; ++pass) {
        if (pass == 1) // moved by at most 0.1 skin in x and y: no rebuild
            for (std::size_t i = 0; i < s.n_fluid; ++i) {
                s.x[i] += step(rng);
                s.y[i] += step(rng);
            }
        sph::Rates with, without;
        adami.evaluate(s, with);
        force_only.evaluate(s, without);
        // The direct sums.
        const std::size_t nw = s.size() - s.n_fluid;
        std::vector<double> p_w(nw), rho_w(nw), m_w(nw);
        for (std::size_t w = 0; w < nw; ++w) {
            const std::size_t iw = s.n_fluid + w;
            double num = 0, den = 0, density = 0;
            for (std::size_t j = 0; j < s.size(); ++j) {
                const double dx = s.x[iw] - s.x[j], dy = s.y[iw] - s.y[j];
                const double r = std::hypot(dx, dy);
                if (r >= support)
                    continue;
                if (j < s.n_fluid) {
                    num += sph::wallPressureSummand(sph::pressureFromDensity(s.rho[j], ph),
                                                    s.rho[j], ph.gravity, dy, k.W(r));
                    den += k.W(r);
                } else {
                    density += k.W(r);
                }
            }
            p_w[w] = sph::wallPressure(num, den);
            rho_w[w] = sph::densityFromPressure(p_w[w], ph);
            m_w[w] = rho_w[w] * sph::wallVolume(cfg.dx, cfg.boundary_spacing, density);
        }
        double largest = 0, worst = 0;
        std::size_t near_wall = 0;
        for (std::size_t i = 0; i < s.n_fluid; ++i) {
            const double p_i =
                sph::pressureOverDensity2(sph::pressureFromDensity(s.rho[i], ph), s.rho[i]);
            Eigen::Vector2d a = Eigen::Vector2d::Zero();
            double div = 0;
            for (std::size_t w = 0; w < nw; ++w) {
                const std::size_t iw = s.n_fluid + w;
                const double dx = s.x[i] - s.x[iw], dy = s.y[i] - s.y[iw];
                const double r2 = dx * dx + dy * dy;
                if (r2 >= support * support)
                    continue;
                const sph::FluidPair pair{.dx = dx,
                                          .dy = dy,
                                          .r2 = r2,
                                          .F = k.gradientFactor(std::sqrt(r2)),
                                          .du = s.u[i],
                                          .dv = s.v[i],
                                          .rho_i = s.rho[i],
                                          .rho_j = rho_w[w],
                                          .inv_rho_j = 1.0 / rho_w[w]};
                a += m_w[w] *
                     sph::momentumPair(
                         pair, sph::pressurePair(p_i, sph::pressureOverDensity2(p_w[w], rho_w[w])));
                div += m_w[w] * sph::continuityPair(pair);
            }
            near_wall += a.squaredNorm() > 0;
            const double got[3] = {with.ax[i] - without.ax[i], with.ay[i] - without.ay[i],
                                   with.drho[i] - without.drho[i]};
            const double want[3] = {a.x(), a.y(), s.rho[i] * div};
            for (int q = 0; q < 3; ++q) {
                largest = std::max(largest, std::abs(want[q]));
                worst = std::max(worst, std::abs(got[q] - want[q]));
            }
        }
        EXPECT_GT(near_wall, 40u) << "pass " << pass; // the wall rows: the test is not empty
        EXPECT_LE(worst, 1e-9 * largest) << "pass " << pass;
    }
}

} // namespace
