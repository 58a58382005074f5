// Dam break at dx = 0.01 m (cases/dam_break.toml) against the experiment of Martin & Moyce
// (1952), square column a = 0.5 m: surge front Z = front_x / a and residual column height
// H = column_height / a against T = t sqrt(g/a). Data: tests/data/ (source noted there), compiled
// into sph_run.
#include "run_case.hpp"
#include "sph/run/errors.hpp"

#include <gtest/gtest.h>

namespace {

TEST(DamBreak, FrontAndColumnAgainstMartinMoyce) {
    // The whole run (0.6 s, tau = 2.66) with the case's settings; the front meets the obstacle
    // (x = 1.0 m, Z = 2) near t = 0.25 s.
    const auto run =
        sph::testing::runCase("cases/dam_break.toml", {sph::parseOverride("output.times=[]")});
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

    // Column height over the whole run (the experiment's points to tau = 2.6). With the wall
    // particles in the pressure and continuity sums (physics.wall_model = "adami", the default)
    // no fluid stands on the wall; with eq. (7) alone a film stands proud from tau ~ 1.3 on and
    // the height reads up to 0.106 a high (docs/WALLS.md).
    double worst_h = 0;
    int nh = 0;
    for (const auto& [T, H] : sph::run::martinMoyceHeight()) {
        const double t = T * tscale;
        if (t > run.rows.back().t || T > 2.6)
            break;
        const double hs = sph::run::interpolateRows(run.rows, t, &sph::Metrics::column_height) / a;
        std::printf("  tau %.2f  H(M&M) %.2f  H(SPH) %.3f  %+.3f\n", T, H, hs, hs - H);
        worst_h = std::max(worst_h, std::abs(hs - H));
        ++nh;
    }
    ASSERT_GE(nh, 5);
    std::printf("dam break column height vs Martin & Moyce: %d points to tau = 2.6, worst |dH| "
                "%.3f\n",
                nh, worst_h);
    // Tolerance 0.03 a: the height is read off particles (resolution dx/2 = 0.01 a) and the
    // experimental values are read from a plot to about 0.02 a; measured worst 0.023 a. A column
    // that slumps too fast or too slowly by a twentieth of its height, or a wall film two
    // particles high, fails it.
    EXPECT_LT(worst_h, 0.03);
}

} // namespace
