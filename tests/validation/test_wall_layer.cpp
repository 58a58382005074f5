// Diagnosis of the fluid layer that stands on the dam break's left wall with eq. (7) walls and of
// the hydrostatic tank's high bottom pressure: the forces per unit mass on the particles next to a
// wall, by term, from the pair terms of physics.hpp summed over every neighbour, and the kernel
// truncation there. Prints tables (docs/WALLS.md quotes them) and asserts that the terms add up to
// the solver's own rates (so the decomposition is the model's), plus the properties of the
// truncation that the explanation rests on.
#include "run_case.hpp"
#include "sph/kernel.hpp"
#include "sph/physics.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

namespace {

using sph::CubicSplineKernel;

/// One particle's rates split by term (m/s^2, kg/m^3/s) and its kernel sums.
struct Terms {
    double apx_i = 0, apy_i = 0; ///< pressure sum, the particle's own P_i/rho_i^2 half
    double apx_j = 0, apy_j = 0; ///< pressure sum, the neighbours' P_j/rho_j^2 half
    double avx = 0, avy = 0;     ///< artificial viscosity
    double abx = 0, aby = 0;     ///< boundary force eq. (7)
    double drho_cont = 0, drho_diff = 0;
    double shepard = 0;      ///< sum_j m/rho_j W_ij, self included (1 in the bulk)
    double gwx = 0, gwy = 0; ///< sum_j m/rho_j grad_i W_ij (1/m; 0 in the bulk)
    double myy = 0, mxx = 0; ///< -sum_j m/rho_j F dy^2 (1 in the bulk): gradient scale
    double p = 0, rho = 0, v = 0;
};

Terms termsOf(const sph::Simulation& sim, std::size_t i) {
    const auto& s = sim.storedParticles();
    const auto& cfg = sim.config();
    const auto& ph = cfg.physics;
    const CubicSplineKernel k(cfg.h());
    const double m = cfg.mass(), h = cfg.h(), sup2 = k.support() * k.support();
    const auto& pr = sim.pressure();
    Terms t;
    t.p = pr[i];
    t.rho = s.rho[i];
    t.v = s.v[i];
    const double pi_over = sph::pressureOverDensity2(pr[i], s.rho[i]);
    t.shepard = m / s.rho[i] * k.W(0.0);
    double div = 0, diff = 0;
    for (std::size_t j = 0; j < s.n_fluid; ++j) {
        if (j == i || s.lost[j])
            continue;
        const double dx = s.x[i] - s.x[j], dy = s.y[i] - s.y[j], r2 = dx * dx + dy * dy;
        if (r2 >= sup2)
            continue;
        const double r = std::sqrt(r2);
        const sph::FluidPair pair{.dx = dx,
                                  .dy = dy,
                                  .r2 = r2,
                                  .F = sph::kernelGradientFactor(k, r),
                                  .du = s.u[i] - s.u[j],
                                  .dv = s.v[i] - s.v[j],
                                  .rho_i = s.rho[i],
                                  .rho_j = s.rho[j],
                                  .inv_rho_j = 1.0 / s.rho[j]};
        const Eigen::Vector2d ai = m * sph::momentumPair(pair, pi_over);
        const Eigen::Vector2d aj =
            m * sph::momentumPair(pair, sph::pressureOverDensity2(pr[j], s.rho[j]));
        const Eigen::Vector2d av =
            m *
            sph::momentumPair(pair, sph::artificialViscosity(pair, h, ph.c0, ph.alpha, ph.beta));
        t.apx_i += ai.x();
        t.apy_i += ai.y();
        t.apx_j += aj.x();
        t.apy_j += aj.y();
        t.avx += av.x();
        t.avy += av.y();
        div += sph::continuityPair(pair);
        diff += sph::densityDiffusionPair(pair, sph::hydrostaticDensityGradient(ph));
        const double V = m / s.rho[j];
        t.shepard += V * k.W(r);
        t.gwx += V * pair.F * dx;
        t.gwy += V * pair.F * dy;
        t.mxx -= V * pair.F * dx * dx;
        t.myy -= V * pair.F * dy * dy;
    }
    t.drho_cont = s.rho[i] * m * div;
    t.drho_diff = ph.delta * h * ph.c0 * m * diff;
    for (std::size_t j = s.n_fluid; j < s.size(); ++j) {
        if (s.lost[j])
            continue;
        const Eigen::Vector2d d(s.x[i] - s.x[j], s.y[i] - s.y[j]);
        const Eigen::Vector2d f = sph::tangMaoBoundaryForce(d, ph.A, ph.n, ph.r0);
        t.abx += f.x();
        t.aby += f.y();
    }
    return t;
}

/// Mean of the terms over a group of particles.
struct Mean {
    Terms sum;
    int n = 0;
    void add(const Terms& t) {
        const double* a = &t.apx_i;
        double* b = &sum.apx_i;
        for (std::size_t q = 0; q < sizeof(Terms) / sizeof(double); ++q)
            b[q] += a[q];
        ++n;
    }
    Terms mean() const {
        Terms t = sum;
        double* b = &t.apx_i;
        for (std::size_t q = 0; q < sizeof(Terms) / sizeof(double); ++q)
            b[q] /= std::max(n, 1);
        return t;
    }
};

void printHeader() {
    std::printf("  %-14s %4s %7s %7s %8s %8s %8s %8s %7s %7s %7s %8s %8s %6s %7s %6s\n", "group",
                "n", "p(Pa)", "v", "ay_pi", "ay_pj", "ay_visc", "ay_bnd", "ax_pi", "ax_pj",
                "ax_bnd", "drho_c", "drho_d", "shep", "gW_x", "M_yy");
}

void printRow(const std::string& name, const Mean& g) {
    const Terms t = g.mean();
    std::printf("  %-14s %4d %7.0f %7.3f %8.2f %8.2f %8.2f %8.2f %7.1f %7.1f %7.1f %8.2f %8.2f "
                "%6.3f %7.1f %6.3f\n",
                name.c_str(), g.n, t.p, t.v, t.apy_i, t.apy_j, t.avy, t.aby, t.apx_i, t.apx_j,
                t.abx, t.drho_cont, t.drho_diff, t.shepard, t.gwx, t.myy);
}

/// The terms add up to the solver's own rates for particle i (the decomposition is the model).
void expectSumsToRates(const sph::Simulation& sim, std::size_t i, const Terms& t) {
    const auto& r = sim.rates();
    const double g = sim.config().physics.gravity;
    // The solver's rates were evaluated with the leapfrog's half-step velocities, these with the
    // kicked ones: the velocity terms (viscosity, continuity) differ by O(dt a).
    EXPECT_NEAR(t.apx_i + t.apx_j + t.avx + t.abx, r.ax[i], 1e-2 * (1 + std::abs(r.ax[i])));
    EXPECT_NEAR(t.apy_i + t.apy_j + t.avy + t.aby - g, r.ay[i], 1e-2 * (1 + std::abs(r.ay[i])));
    EXPECT_NEAR(t.drho_cont + t.drho_diff, r.drho[i], 1e-2 * (1 + std::abs(r.drho[i])));
}

TEST(WallLayer, ForcesOnTheDamBreakWallLayer) {
    // dx = 0.02 keeps this a diagnostic (seconds); SPH_WALL_DX=0.01 for the paper's resolution.
    const char* env = std::getenv("SPH_WALL_DX");
    const double dx = env ? std::atof(env) : 0.02;
    int checked = 0;
    Mean late[3]; // columns 0-2 below their top three, averaged over t = 0.2..0.4 s
    const auto run = sph::testing::runCase(
        "cases/dam_break.toml",
        {sph::parseOverride("time.end=0.4"), sph::parseOverride("output.times=[]"),
         sph::parseOverride(fmt::format("particles.dx={}", dx)),
         sph::parseOverride("physics.wall_model=force_only"), sph::parseOverride("time.relax=0.3"),
         sph::parseOverride("output.metrics_interval=0.01")},
        [&](const sph::Simulation& sim) {
            const double t = sim.time();
            const auto& s = sim.storedParticles();
            // Columns by distance from the left wall's face (x = 0): column c holds x in
            // [c dx, (c+1) dx) + dx/2 +- dx/2; rows counted down from each column's top.
            std::vector<std::vector<std::size_t>> col(5);
            for (std::size_t i = 0; i < s.n_fluid; ++i) {
                if (s.lost[i] || s.y[i] < 2 * dx)
                    continue;
                const auto c = static_cast<long>(std::floor(s.x[i] / dx));
                if (c >= 0 && c < 5)
                    col[static_cast<std::size_t>(c)].push_back(i);
            }
            const bool print = std::abs(t * 10 - std::round(t * 10)) < 1e-6;
            for (std::size_t c = 0; c < 3 && t > 0.2 - 1e-9; ++c)
                for (std::size_t q = 3; q < col[c].size(); ++q)
                    late[c].add(termsOf(sim, col[c][q]));
            if (!print)
                return;
            std::printf("dam break dx = %.3f, t = %.2f s (tau = %.2f): top of each column "
                        "(m):",
                        dx, t, t * std::sqrt(9.81 / 0.5));
            for (auto& c : col) {
                std::sort(c.begin(), c.end(), [&](auto a, auto b) { return s.y[a] > s.y[b]; });
                std::printf(" %.3f", c.empty() ? 0.0 : s.y[c.front()]);
            }
            std::printf("\n");
            printHeader();
            for (std::size_t c = 0; c < col.size(); ++c) {
                Mean top, below;
                for (std::size_t q = 0; q < col[c].size(); ++q) {
                    const Terms tm = termsOf(sim, col[c][q]);
                    if (checked < 50) {
                        expectSumsToRates(sim, col[c][q], tm);
                        ++checked;
                    }
                    (q < 3 ? top : below).add(tm);
                }
                printRow(fmt::format("col{} top3", c), top);
                printRow(fmt::format("col{} below", c), below);
            }
        });
    std::printf("dam break dx = %.3f, columns 0-2 below their top three, mean over the rows at "
                "t = 0.20..0.40 s:\n",
                dx);
    printHeader();
    for (int c = 0; c < 3; ++c)
        printRow(fmt::format("col{} below", c), late[c]);
    // The wall layer descends more slowly than the fluid beside it, and the wall holds it up: the
    // eq. (7) force has a mean upward (tangential) component under the one-sided pressure pull.
    EXPECT_GT(late[0].mean().v, late[1].mean().v);
    EXPECT_GT(late[0].mean().aby, 0.0);
    EXPECT_EQ(run.lost, 0u);
    EXPECT_GT(checked, 0);
}

TEST(WallLayer, HydrostaticTankBottomRows) {
    const char* env = std::getenv("SPH_WALL_DX");
    const double dx = env ? std::atof(env) : 0.02;
    Terms rows_mean[4];
    int rows_n[4] = {0, 0, 0, 0};
    double surface = 0;
    sph::testing::runCase(
        "cases/hydrostatic_tank.toml",
        {sph::parseOverride("time.end=1.0"), sph::parseOverride("output.times=[]"),
         sph::parseOverride(fmt::format("particles.dx={}", dx)),
         sph::parseOverride("physics.wall_model=force_only"), sph::parseOverride("time.relax=0.3")},
        [&](const sph::Simulation& sim) {
            if (sim.time() < 1.0 - 1e-9)
                return;
            const auto& s = sim.storedParticles();
            surface = 0;
            for (std::size_t i = 0; i < s.n_fluid; ++i)
                surface = std::max(surface, s.y[i] + 0.5 * dx);
            Mean rows[4];
            for (std::size_t i = 0; i < s.n_fluid; ++i) {
                const auto r = static_cast<long>(std::floor(s.y[i] / dx));
                if (r < 0 || r >= 4 || s.x[i] < 0.1 || s.x[i] > 0.4)
                    continue;
                const Terms tm = termsOf(sim, i);
                expectSumsToRates(sim, i, tm);
                rows[r].add(tm);
            }
            std::printf("hydrostatic tank dx = %.3f, t = %.2f s, surface %.4f m; rows from the "
                        "floor, central 60 %%:\n",
                        dx, sim.time(), surface);
            printHeader();
            for (int r = 0; r < 4; ++r) {
                printRow(fmt::format("row{}", r), rows[r]);
                rows_mean[r] = rows[r].mean();
                rows_n[r] = rows[r].n;
            }
            for (int r = 0; r < 4; ++r) {
                const double depth = surface - (r + 0.5) * dx;
                std::printf("  row%d: p / (rho0 g depth) = %.4f\n", r,
                            rows_mean[r].p / (1000 * 9.81 * depth));
            }
        });
    ASSERT_GT(rows_n[0], 0);
    // The truncation the explanation rests on: the bottom row sees about half a kernel
    // (Shepard sum well below 1, an upward-pointing one-sided kernel gradient) and the row three
    // spacings up sees a whole one.
    EXPECT_LT(rows_mean[0].shepard, 0.9);
    EXPECT_GT(rows_mean[3].shepard, 0.95);
}

} // namespace

namespace {

TEST(WallLayer, NoFluidStandsOnTheWalls) {
    // wall_layer_excess (metrics.csv): how far the fluid column next to a side wall stands above
    // the surface three spacings further in. Target (accuracy near walls): at most one spacing
    // at every output time, dx = 0.01. Window, from the physics: until the surge front reaches
    // the far wall (front_x within 4 dx of x = 1.5 m); after that the water running up that wall
    // is a thin jet, which the metric measures too, and which is physical (printed, not
    // asserted). Asserted: the case's walls (physics.wall_model = "adami") stay within one
    // spacing (measured 0.15 dx worst); and the control -- eq. (7) alone holds the known layer
    // (measured 3.5 dx at t = 0.36 s), so the metric must see more than 3 spacings there.
    const double dx = 0.01, far_wall = 1.5;
    for (const std::string model : {"adami", "force_only"}) {
        const auto run = sph::testing::runCase(
            "cases/dam_break.toml", {sph::parseOverride("output.times=[]"),
                                     sph::parseOverride(fmt::format("particles.dx={}", dx)),
                                     sph::parseOverride("physics.wall_model=" + model),
                                     sph::parseOverride("output.metrics_interval=0.01")});
        double worst = 0, worst_t = 0;
        std::string series, after;
        for (const auto& m : run.rows) {
            const std::string row = fmt::format(" {:.2f}:{:.1f}", m.t, m.wall_layer_excess / dx);
            if (m.front_x >= far_wall - 4 * dx) {
                after += row;
                continue;
            }
            series += row;
            if (m.wall_layer_excess > worst) {
                worst = m.wall_layer_excess;
                worst_t = m.t;
            }
        }
        fmt::print("wall_layer_excess / dx, {} wall (t: excess):{}\n  worst {:.2f} dx at t = "
                   "{:.2f} s\n  after the surge reaches the far wall (run-up, not asserted):{}\n",
                   model, series, worst / dx, worst_t, after);
        if (model == "force_only") {
            EXPECT_GT(worst, 3 * dx)
                << "the metric no longer sees the force-only wall's layer:" << series;
        } else {
            EXPECT_LE(worst, dx) << "fluid stands on a wall:" << series;
        }
    }
}

} // namespace

namespace {

/// How far the dam's column at rest (t = 0, after the relaxation) is from hydrostatics, p =
/// rho0 g (surface - y) with the surface at the top row's top edge, over rho0 g H: the worst
/// fluid particle (and its height) and the RMS over all of them. `settings` are --set overrides.
struct RestPressure {
    double worst = 0, rms = 0, worst_y = 0;
};

RestPressure pressureAtRest(const std::vector<std::string>& settings) {
    RestPressure out;
    bool seen = false;
    std::vector<sph::Override> overrides = {sph::parseOverride("time.end=0.01"),
                                            sph::parseOverride("output.times=[]")};
    for (const auto& set : settings)
        overrides.push_back(sph::parseOverride(set));
    sph::testing::runCase("cases/dam_break.toml", overrides, [&](const sph::Simulation& sim) {
        if (seen || sim.time() != 0.0)
            return;
        seen = true;
        const auto& s = sim.storedParticles();
        const auto& p = sim.pressure();
        const double rho_g = sim.config().physics.rho0 * sim.config().physics.gravity;
        double surface = 0;
        for (std::size_t i = 0; i < s.n_fluid; ++i)
            surface = std::max(surface, s.y[i] + 0.5 * sim.config().dx);
        double sum2 = 0;
        for (std::size_t i = 0; i < s.n_fluid; ++i) {
            const double dev = std::abs(p[i] - rho_g * (surface - s.y[i])) / (rho_g * surface);
            sum2 += dev * dev;
            if (dev > out.worst) {
                out.worst = dev;
                out.worst_y = s.y[i];
            }
        }
        out.rms = std::sqrt(sum2 / double(s.n_fluid));
    });
    EXPECT_TRUE(seen) << "no metrics row at t = 0";
    return out;
}

void printRestPressure(const std::string& what, const RestPressure& r) {
    fmt::print("{}, t = 0: worst |p - rho0 g (H - y)| = {:.3f} rho0 g H (at y = {:.3f} m), RMS "
               "{:.4f}\n",
               what, r.worst, r.worst_y, r.rms);
}

TEST(WallLayer, PressureAtRestBeforeTheDamBreaks) {
    // The first figure panel (t = 0) colours the column at rest by pressure. Reference:
    // hydrostatics, p = rho0 g (surface - y), surface = the top row's top edge. Target (accuracy
    // near walls): no fluid particle more than 10 % of rho0 g H off it, at dx = 0.01.
    // - The case as shipped starts from the loader's compressed hydrostatic lattice, with no
    //   relaxation: that start is asserted (measured 0.0 %, RMS 0.0 %; a density set by the wrong
    //   depth or EOS shows here).
    // - The column the walls hold at rest, after a 0.1 s settling: asserted for the case's walls
    //   (physics.wall_model = "adami"; measured 2.6 %, RMS 0.5 %); eq. (7) alone is printed, not
    //   asserted: its bottom rows are speckled (measured 94 %, RMS 6.0 %; 29 %, RMS 3.6 % after
    //   0.3 s).
    const RestPressure start = pressureAtRest({});
    printRestPressure("the case's start (no relaxation)", start);
    EXPECT_LE(start.worst, 0.10);
    for (const std::string model : {"force_only", "adami"}) {
        const RestPressure r = pressureAtRest({"physics.wall_model=" + model, "time.relax=0.1"});
        printRestPressure(model + " wall, settled 0.1 s", r);
        if (model == "adami") {
            EXPECT_LE(r.worst, 0.10);
        }
    }
}

TEST(WallLayer, PressureAtRestWithShifting) {
    // The same column at rest with particle shifting on (physics.shifting = "delta_plus"), both
    // wall models, against the same reference (hydrostatics) and target (no particle more than
    // 10 % of rho0 g H off it, dx = 0.01). Asserted for the Adami wall (measured 3.2 %, RMS
    // 0.50 % on an even lattice after a 0.3 s relaxation; shifted along the wall, or with the wall
    // particles in the shifting sums, it was 61-73 %, which this catches). Printed for the
    // force-only wall: shifting does not cure its speckle (measured 76 %, RMS 5.6 %, against 29
    // %, 3.6 % without).
    for (const std::string model : {"force_only", "adami"}) {
        const RestPressure r = pressureAtRest(
            {"physics.wall_model=" + model, "physics.shifting=delta_plus", "time.relax=0.1"});
        printRestPressure(model + " wall, delta_plus shifting", r);
        if (model == "adami") {
            EXPECT_LE(r.worst, 0.10);
        }
    }
}

} // namespace
