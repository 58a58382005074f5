// The evaluator's fluid sums against their definition, two ways, with every fluid term on
// (pressure, artificial viscosity, density diffusion, energy, XSPH) and with the default terms
// (energy and XSPH off: on a CPU with AVX2 the loop in intrinsics), for both kernels, at the
// neighbour list's build and again after the particles have moved without a rebuild (the lists
// then hold many pairs between 2h and 2h + skin, beyond the support):
// - physics: the pair terms of physics.hpp summed directly over every other particle within the
//   support (an O(N^2) loop, in index order), to 1e-10 of each quantity's largest value: the
//   sums differ only in the order of their additions (some 30 terms, mostly of one sign, so
//   their rounding differs by a few 1e-16 of the largest). It fails when a pair beyond the
//   support adds anything that is not a zero, or a term or factor is wrong.
// - rounding: the same terms for the pairs within the support (r^2 < (2h)^2), each formed by
//   the pair functions from i's side and added one by one in i's list order, with the final
//   factors as fluid_pairs.cpp forms them. The loop evaluates each pair once and adds j's term
//   (the same bits as j's side would form it) to j, so both sums hold the same n terms in
//   another order. Recursive summation of n terms in any order is within gamma_{n-1} A of the
//   exact sum (A = sum of |terms|, gamma_k = k u / (1 - k u) <= n u, u = 2^-53), so the two
//   within 2 n u A; the shared factors (at most three roundings more on each side, on values
//   below M = factors x A, + g for ay) add 6 u M: particle by particle the results must agree
//   to 2 (n + 3) u M. That is some 1e-14 of M, where a missing, doubled or wrong-signed pair
//   term is of the order of M / n: it fails when the loop leaves out or repeats a pair, adds
//   j's term with the wrong sign or to the wrong particle, or drops a term at a lane or list end.
// - threads: 1 to 4 threads give the same bits (the loop's row phases fix every sum's order),
//   with the intrinsics loops' records in one array and in each thread's ring.
#include "fluid_pairs.hpp"
#include "sph/case_settings.hpp"
#include "sph/kernel.hpp"
#include "sph/physics.hpp"
#include "sph/rates.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <omp.h>
#include <optional>
#include <random>
#include <vector>

#include <gtest/gtest.h>

namespace {

struct Direct {
    explicit Direct(std::size_t n) : ax(n), ay(n), drho(n), de(n), xu(n), xv(n) {}
    std::vector<double> ax, ay, drho, de, xu, xv;
};

/// Particle i's P / rho^2, as the evaluator's pressure phase forms it.
double pOverRho2(const sph::ParticleSet& s, const sph::PhysicsParams& ph, std::size_t i) {
    return sph::pressureOverDensity2(sph::pressureFromDensity(s.rho[i], ph), s.rho[i]);
}

/// The pair (i, j) of `s`: r_ij = (dx, dy), |r_ij|^2 = r2, kernel gradient factor F.
sph::FluidPair pairOf(const sph::ParticleSet& s, std::size_t i, std::size_t j, double dx, double dy,
                      double r2, double F) {
    return {.dx = dx,
            .dy = dy,
            .r2 = r2,
            .F = F,
            .du = s.u[i] - s.u[j],
            .dv = s.v[i] - s.v[j],
            .rho_i = s.rho[i],
            .rho_j = s.rho[j],
            .inv_rho_j = 1.0 / s.rho[j]};
}

template <class Kernel> Direct directSums(const sph::ParticleSet& s, const sph::SolverConfig& cfg) {
    const sph::PhysicsParams& ph = cfg.physics;
    const Kernel k(cfg.h());
    const double m = cfg.mass(), h = cfg.h();
    const std::size_t n = s.n_fluid;
    Direct d(n);
    const auto por2 = [&](std::size_t i) { return pOverRho2(s, ph, i); };
    for (std::size_t i = 0; i < n; ++i) {
        double ax = 0, ay = 0, div = 0, diff = 0, heat = 0, xs_u = 0, xs_v = 0;
        for (std::size_t j = 0; j < n; ++j) {
            const double dx = s.x[i] - s.x[j], dy = s.y[i] - s.y[j];
            const double r = std::sqrt(dx * dx + dy * dy);
            if (j == i || r >= k.support())
                continue;
            const sph::FluidPair p = pairOf(s, i, j, dx, dy, dx * dx + dy * dy, k.dWdr(r) / r);
            const double pij = sph::artificialViscosity(p, h, ph.c0, ph.alpha, ph.beta);
            const Eigen::Vector2d a =
                sph::momentumPair(p, sph::pressurePair(por2(i), por2(j)) + pij);
            ax += a.x();
            ay += a.y();
            div += sph::continuityPair(p);
            diff += sph::densityDiffusionPair(p, sph::hydrostaticDensityGradient(ph));
            heat += sph::energyPair(p, pij);
            const Eigen::Vector2d c = sph::xsphPair(p, k.W(r));
            xs_u += c.x();
            xs_v += c.y();
        }
        // Eqs. (1)-(3) with the factors every pair shares, as the evaluator's comments state.
        d.ax[i] = m * ax;
        d.ay[i] = m * ay - ph.gravity;
        d.drho[i] = s.rho[i] * m * div + ph.delta * h * ph.c0 * m * diff;
        d.de[i] = m * (por2(i) * s.rho[i] * div + heat);
        d.xu[i] = ph.xsph * m * xs_u;
        d.xv[i] = ph.xsph * m * xs_v;
    }
    return d;
}

/// The pairs within the support in i's list order, each term and each final factor as
/// fluid_pairs.cpp forms them, and (`bound`) each result's rounding tolerance 2 (n + 3) u M
/// (see the file's comment).
template <class Kernel>
Direct listOrderSums(const sph::ParticleSet& s, const sph::SolverConfig& cfg,
                     const sph::NeighbourList& nbrs, Direct& bound) {
    const sph::PhysicsParams& ph = cfg.physics;
    const Kernel k(cfg.h());
    const double m = cfg.mass(), h = cfg.h(), support2 = k.support() * k.support();
    const double diffusion_coef = ph.delta * h * ph.c0;
    const double hydro_grad = sph::hydrostaticDensityGradient(ph);
    const double u = std::numeric_limits<double>::epsilon() / 2;
    const std::size_t n = s.n_fluid;
    Direct d(n);
    bound = Direct(n);
    const auto por2 = [&](std::size_t i) { return pOverRho2(s, ph, i); };
    for (std::size_t i = 0; i < n; ++i) {
        double ax = 0, ay = 0, div = 0, diff = 0, heat = 0, xs_u = 0, xs_v = 0;
        Direct a_sum(1); // sums of |term|
        double a_div = 0, a_diff = 0;
        std::size_t terms = 0;
        nbrs.full().forEach(i, [&](std::size_t j) {
            const double dx = s.x[i] - s.x[j], dy = s.y[i] - s.y[j];
            const double r2 = dx * dx + dy * dy;
            if (!(r2 < support2))
                return;
            ++terms;
            const double r = std::sqrt(r2);
            const sph::FluidPair p = pairOf(s, i, j, dx, dy, r2, sph::kernelGradientFactor(k, r));
            div += sph::continuityPair(p);
            a_div += std::abs(sph::continuityPair(p));
            const double pij = sph::artificialViscosity(p, h, ph.c0, ph.alpha, ph.beta);
            const double coef = sph::pressurePair(por2(i), por2(j)) + pij;
            heat += sph::energyPair(p, pij);
            a_sum.de[0] += std::abs(sph::energyPair(p, pij));
            const Eigen::Vector2d a = sph::momentumPair(p, coef);
            ax += a.x();
            ay += a.y();
            a_sum.ax[0] += std::abs(a.x());
            a_sum.ay[0] += std::abs(a.y());
            const Eigen::Vector2d c = sph::xsphPair(p, k.W(r));
            xs_u += c.x();
            xs_v += c.y();
            a_sum.xu[0] += std::abs(c.x());
            a_sum.xv[0] += std::abs(c.y());
            diff += sph::densityDiffusionPair(p, hydro_grad);
            a_diff += std::abs(sph::densityDiffusionPair(p, hydro_grad));
        });
        d.ax[i] = m * ax + 0.0;
        d.ay[i] = (m * ay - ph.gravity) + 0.0;
        double drho = s.rho[i] * m * div;
        drho += diffusion_coef * m * diff;
        d.drho[i] = drho + 0.0;
        d.de[i] = m * (por2(i) * s.rho[i] * div + heat);
        d.xu[i] = ph.xsph * m * xs_u;
        d.xv[i] = ph.xsph * m * xs_v;
        const double tol = 2.0 * double(terms + 3) * u;
        bound.ax[i] = tol * m * a_sum.ax[0];
        bound.ay[i] = tol * (m * a_sum.ay[0] + ph.gravity);
        bound.drho[i] = tol * (s.rho[i] * m * a_div + diffusion_coef * m * a_diff);
        bound.de[i] = tol * m * (std::abs(por2(i) * s.rho[i]) * a_div + a_sum.de[0]);
        bound.xu[i] = tol * std::abs(ph.xsph) * m * a_sum.xu[0];
        bound.xv[i] = tol * std::abs(ph.xsph) * m * a_sum.xv[0];
    }
    return d;
}

/// got[i] within bound[i] of want[i], every particle.
void expectWithinRounding(const std::vector<double>& got, const std::vector<double>& want,
                          const std::vector<double>& bound, const char* what) {
    ASSERT_EQ(got.size(), want.size()) << what;
    for (std::size_t i = 0; i < want.size(); ++i)
        ASSERT_LE(std::abs(got[i] - want[i]), bound[i])
            << what << " of particle " << i << ": " << got[i] << " against " << want[i];
}

void expectBitwise(const std::vector<double>& got, const std::vector<double>& want,
                   const char* what) {
    ASSERT_EQ(got.size(), want.size()) << what;
    for (std::size_t i = 0; i < want.size(); ++i)
        ASSERT_EQ(std::bit_cast<std::uint64_t>(got[i]), std::bit_cast<std::uint64_t>(want[i]))
            << what << " of particle " << i << ": " << got[i] << " against " << want[i];
}

void expectClose(const std::vector<double>& got, const std::vector<double>& want,
                 const char* what) {
    ASSERT_EQ(got.size(), want.size()) << what;
    double scale = 0;
    for (double w : want)
        scale = std::max(scale, std::abs(w));
    ASSERT_GT(scale, 0.0) << what << " is zero everywhere: the test would not test it";
    for (std::size_t i = 0; i < want.size(); ++i)
        ASSERT_NEAR(got[i], want[i], 1e-10 * scale) << what << " of particle " << i;
}

/// `all_terms`: energy and XSPH on (the compiler-vectorised loop); off, the default terms, which
/// on a CPU with AVX2 take the loop written in intrinsics.
template <class Kernel> void checkAgainstDirectSums(sph::KernelType kernel, bool all_terms) {
    sph::SolverConfig cfg = sph::defaultSettings().solver;
    cfg.dx = 0.01;
    cfg.physics.kernel = kernel;
    cfg.physics.c0 = 20.0;
    cfg.physics.alpha = 0.1;
    cfg.physics.delta = 0.1;
    cfg.physics.energy = all_terms;
    cfg.physics.xsph = all_terms ? 0.5 : 0.0;
    cfg.physics.wall_model = sph::WallModel::ForceOnly; // no walls: the fluid sums alone
    // A jittered 14 x 12 lattice, random velocities (some pairs approach, some separate, so the
    // viscosity is on for some) and densities around rho0.
    sph::ParticleSet s;
    s.n_fluid = 14 * 12;
    s.resize(s.n_fluid);
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> jitter(-0.15, 0.15), speed(-0.5, 0.5), rho(-4.0, 4.0);
    for (std::size_t j = 0; j < 12; ++j)
        for (std::size_t i = 0; i < 14; ++i) {
            const std::size_t q = j * 14 + i;
            s.x[q] = cfg.dx * (double(i) + jitter(rng));
            s.y[q] = cfg.dx * (double(j) + jitter(rng));
            s.u[q] = speed(rng);
            s.v[q] = speed(rng);
            s.rho[q] = 1000.0 + rho(rng);
        }
    const double h = cfg.h(), skin = sph::kNeighbourSkin * h;
    // Three domains: one with empty rows of cells above and below the fluid, and two whose top
    // row of cells holds particles, one with an even and one with an odd count of rows (the
    // pair loop's last row then of either phase).
    const sph::Bounds roomy{-0.1, -0.1, 0.3, 0.3};
    double cell = 0; // the list's cells, as its first build makes them
    {
        sph::RateEvaluator probe(cfg, s, roomy);
        sph::Rates unused;
        probe.evaluate(s, unused);
        cell = 1.0 / probe.fluidNeighbours().grid().geometry().inv_cell;
    }
    const double top = *std::max_element(s.y.begin(), s.y.end()) + 0.25 * cell;
    for (const int top_rows : {0, 6, 7}) {
        const sph::Bounds box =
            top_rows == 0 ? roomy
                          : sph::Bounds{-0.1, top - (double(top_rows) - 0.5) * cell, 0.3, top};
        sph::RateEvaluator ev(cfg, s, box);
        const std::vector<double> x0 = s.x, y0 = s.y;
        std::uniform_real_distribution<double> move(-0.2 * skin, 0.2 * skin);
        for (int pass = 0; pass < 2; ++pass) {
            if (pass == 1) // at most 0.29 skin from the build's positions: the list stays valid
                for (std::size_t i = 0; i < s.n_fluid; ++i) {
                    s.x[i] += move(rng);
                    s.y[i] += move(rng);
                }
            sph::Rates r;
            ev.evaluate(s, r);
            ASSERT_EQ(ev.fluidNeighbours().builds(), 1u) << "the list was rebuilt on pass " << pass;
            if (top_rows != 0) {
                const sph::NeighbourGrid& grid = ev.fluidNeighbours().grid();
                ASSERT_EQ(grid.rows(), top_rows);
                ASSERT_GT(grid.rowBegin(top_rows), grid.rowBegin(top_rows - 1))
                    << "the top row is empty";
            }
            // The lists hold pairs beyond the support, which the sums must leave out.
            std::size_t beyond = 0;
            for (std::size_t i = 0; i < s.n_fluid; ++i)
                ev.fluidNeighbours().full().forEach(i, [&](std::size_t j) {
                    beyond += std::hypot(s.x[i] - s.x[j], s.y[i] - s.y[j]) >= 2.0 * h;
                });
            ASSERT_GT(beyond, 100u);
            const Direct d = directSums<Kernel>(s, cfg);
            expectClose(r.ax, d.ax, "ax");
            expectClose(r.ay, d.ay, "ay");
            expectClose(r.drho, d.drho, "drho");
            Direct bound(0);
            const Direct l = listOrderSums<Kernel>(s, cfg, ev.fluidNeighbours(), bound);
            expectWithinRounding(r.ax, l.ax, bound.ax, "ax");
            expectWithinRounding(r.ay, l.ay, bound.ay, "ay");
            expectWithinRounding(r.drho, l.drho, bound.drho, "drho");
            if (all_terms) {
                expectClose(r.de, d.de, "de");
                expectClose(r.xu, d.xu, "xu");
                expectClose(r.xv, d.xv, "xv");
                expectWithinRounding(r.de, l.de, bound.de, "de");
                expectWithinRounding(r.xu, l.xu, bound.xu, "xu");
                expectWithinRounding(r.xv, l.xv, bound.xv, "xv");
            }
            // The same bits on 1 to 4 threads (3: rows handed out unevenly; the even-numbered
            // threads sweep their rows down, the odd-numbered ones up), with the intrinsics
            // loops' records in one array and in each thread's ring (the ring then a few rows
            // of these few particles, whose tasks often cross its end).
            const int threads = omp_get_max_threads();
            struct DefaultsAfter { // however the test ends
                int threads;
                ~DefaultsAfter() {
                    sph::chooseRecordRings(std::nullopt);
                    omp_set_num_threads(threads);
                }
            } restore{threads};
            for (const bool rings : {false, true}) {
                sph::chooseRecordRings(rings ? std::optional<std::size_t>(0) : std::nullopt);
                for (const int t : {1, 2, 3, 4}) {
                    omp_set_num_threads(t);
                    sph::Rates rt;
                    ev.evaluate(s, rt);
                    expectBitwise(rt.ax, r.ax, "ax");
                    expectBitwise(rt.ay, r.ay, "ay");
                    expectBitwise(rt.drho, r.drho, "drho");
                    expectBitwise(rt.de, r.de, "de");
                    expectBitwise(rt.xu, r.xu, "xu");
                    expectBitwise(rt.xv, r.xv, "xv");
                }
            }
        }
        s.x = x0; // the next domain starts from the lattice again
        s.y = y0;
    }
}

} // namespace

TEST(FluidPairs, EvaluatorRatesAreTheDirectSumsCubicSpline) {
    checkAgainstDirectSums<sph::CubicSplineKernel>(sph::KernelType::CubicSpline, true);
}

TEST(FluidPairs, EvaluatorRatesAreTheDirectSumsWendland) {
    checkAgainstDirectSums<sph::WendlandC2Kernel>(sph::KernelType::WendlandC2, true);
}

TEST(FluidPairs, DefaultTermsAreTheDirectSumsCubicSpline) {
    checkAgainstDirectSums<sph::CubicSplineKernel>(sph::KernelType::CubicSpline, false);
}

TEST(FluidPairs, DefaultTermsAreTheDirectSumsWendland) {
    checkAgainstDirectSums<sph::WendlandC2Kernel>(sph::KernelType::WendlandC2, false);
}
