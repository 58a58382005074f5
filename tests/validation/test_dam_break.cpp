// Dam break at dx = 0.01 m (cases/dam_break.toml) against the experiment of Martin & Moyce
// (1952), square column a = 0.5 m: surge front Z = front_x / a and residual column height
// H = column_height / a against T = t sqrt(g/a). Data: tests/data/ (source noted there), compiled
// into sph_run.
#include "run_case.hpp"
#include "sph/run/errors.hpp"

#include <gtest/gtest.h>

namespace {

TEST(DamBreak, FrontAndColumnAgainstMartinMoyce) {
    // Run to 0.4 s: the front meets the obstacle (x = 1.0 m, Z = 2) near t = 0.25 s.
    const auto run =
        sph::testing::runCase("cases/dam_break.toml", {sph::parseOverride("time.end=0.4"),
                                                       sph::parseOverride("output.times=[]")});
    const double a = 0.5, g = run.scene.solver.physics.gravity, tscale = std::sqrt(a / g);
    EXPECT_EQ(run.lost, 0u);

    const auto& front = sph::run::martinMoyceFront();
    ASSERT_FALSE(front.empty());
    double worst = 0, sum = 0;
    int n = 0;
    std::printf("  T      Z(M&M)  Z(SPH)  diff\n");
    for (const auto& [T, Z] : front) {
        const double t = T * tscale;
        if (t > run.rows.back().t)
            break;
        const double zs = sph::run::interpolateRows(run.rows, t, &sph::Metrics::front_x) / a;
        if (zs * a > 0.99) // the obstacle's near corner: the open-floor comparison ends here
            break;
        std::printf("  %.2f   %.2f    %.3f   %+.3f\n", T, Z, zs, zs - Z);
        worst = std::max(worst, std::abs(zs - Z));
        sum += zs - Z;
        ++n;
    }
    ASSERT_GE(n, 4) << "too few comparison points before the obstacle";
    std::printf("dam break front vs Martin & Moyce: %d points, mean Z error %+.3f, worst |dZ| "
                "%.3f\n",
                n, sum / n, worst);
    // Tolerance 0.25 a: the experimental front lags every inviscid computation (SPH, VOF and
    // shallow-water alike) because the column was released by lifting a partition and the floor
    // was not frictionless; the lag grows to about 0.15-0.2 a by T = 1. 0.25 a accepts that lag
    // and still fails a front that runs at Ritter's dry-bed speed (Z = 1 + 2T, 0.7 a ahead at
    // T = 1) or one that stalls.
    EXPECT_LT(worst, 0.25);

    const auto& height = sph::run::martinMoyceHeight();
    // From tau ~ 1.3 on, the first column of particles against the wall is held there by the
    // eq. (7) force and stands proud of the surface (measured: 0.056 a above the particles one
    // spacing further out at tau = 1.33, a film three or four particles wide by tau = 1.8). The
    // comparison is asserted until then and printed after it; README "Validation" reports both.
    constexpr double kFilmTau = 1.35;
    double worst_h = 0, worst_late = 0;
    int nh = 0;
    for (const auto& [T, H] : height) {
        const double t = T * tscale;
        if (t > run.rows.back().t)
            break;
        const double hs = sph::run::interpolateRows(run.rows, t, &sph::Metrics::column_height) / a;
        std::printf("  tau %.2f  H(M&M) %.2f  H(SPH) %.3f  %+.3f%s\n", T, H, hs, hs - H,
                    T > kFilmTau ? "  (wall film: not asserted)" : "");
        if (T > kFilmTau) {
            worst_late = std::max(worst_late, std::abs(hs - H));
            continue;
        }
        worst_h = std::max(worst_h, std::abs(hs - H));
        ++nh;
    }
    ASSERT_GE(nh, 3);
    std::printf("dam break column height vs Martin & Moyce: %d points to tau = %.2f, worst |dH| "
                "%.3f; after it (wall film) worst |dH| %.3f\n",
                nh, kFilmTau, worst_h, worst_late);
    // Tolerance 0.06 a: the height is read off particles (resolution dx/2 = 0.01 a) and the
    // experimental values are read from a plot to about 0.02 a; measured worst 0.027 a.
    // A column that slumps too fast or too slowly by a tenth of its height fails it.
    EXPECT_LT(worst_h, 0.06);
}

} // namespace

namespace {

TEST(DamBreak, AdamiWallsColumnHeightOverTheWholeRun) {
    // physics.wall_model = "adami" (docs/WALLS.md): the wall particles join the pressure and
    // continuity sums, the one-sided pull into the wall and with it the wall's friction go, and
    // the wall column no longer stands proud: the column height follows Martin & Moyce over the
    // whole run (measured worst 0.023 a at dx = 0.01, against 0.106 a with eq. (7) alone).
    const auto run = sph::testing::runCase(
        "cases/dam_break.toml",
        {sph::parseOverride("physics.wall_model=adami"), sph::parseOverride("output.times=[]")});
    const double a = 0.5, g = run.scene.solver.physics.gravity, tscale = std::sqrt(a / g);
    EXPECT_EQ(run.lost, 0u);
    double worst = 0;
    int n = 0;
    for (const auto& [T, H] : sph::run::martinMoyceHeight()) {
        const double t = T * tscale;
        if (t > run.rows.back().t || T > 2.6)
            break;
        const double hs = sph::run::interpolateRows(run.rows, t, &sph::Metrics::column_height) / a;
        std::printf("  adami: tau %.2f  H(M&M) %.2f  H(SPH) %.3f  %+.3f\n", T, H, hs, hs - H);
        worst = std::max(worst, std::abs(hs - H));
        ++n;
    }
    ASSERT_GE(n, 5);
    std::printf("dam break, adami walls: column height vs Martin & Moyce over %d points, worst "
                "|dH| %.3f\n",
                n, worst);
    // Tolerance 0.03 a (issue 12's target): the height is read off particles (dx/2 = 0.01 a) and
    // the experiment from a plot (about 0.02 a).
    EXPECT_LT(worst, 0.03);
}

} // namespace
