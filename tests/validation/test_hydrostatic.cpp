// Hydrostatic tank at rest for 2 s (reference: hydrostatics, p = rho0 g (H - y); a fluid at rest
// stays at rest): cases/hydrostatic_tank.toml, 0.5 m x 0.5 m of water in a closed box built like
// the cases' walls (boundary spacing dx/2, eq. 7 force, wall pressure), relaxed for 0.1 s like
// the dam break.
#include "run_case.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

namespace {

/// Checks the tank at every metrics row (every 0.05 s) of the driver's run.
struct TankWatch : sph::run::RunSink {
    double umax_early = 0, umax_late = 0, ratio_sum = 0, worst_ratio = 1, spread_sum = 0;
    int ratio_n = 0;
    std::string crossed; ///< the first wall crossing seen, if any
    void metrics(const sph::Simulation& sim, const sph::Metrics& m) override {
        const auto& s = sim.particles();
        for (std::size_t i = 0; i < s.n_fluid && crossed.empty(); ++i)
            // No particle crosses a wall: every fluid particle stays inside the wall lines.
            if (s.x[i] <= -0.005 || s.x[i] >= 0.505 || s.y[i] <= -0.005)
                crossed = fmt::format("particle {} crossed a wall at ({:.4f}, {:.4f}) m, t = {} s",
                                      i, s.x[i], s.y[i], sim.time());
        if (sim.time() <= 0.5 + 1e-9)
            umax_early = std::max(umax_early, m.umax);
        if (sim.time() >= 1.5 - 1e-9) {
            umax_late = std::max(umax_late, m.umax);
            // Bottom pressure (metrics p_bottom_ratio: the two lowest rows of the central 60 %).
            ratio_sum += m.p_bottom_ratio;
            spread_sum += m.p_spread;
            ++ratio_n;
            if (std::abs(m.p_bottom_ratio - 1) > std::abs(worst_ratio - 1))
                worst_ratio = m.p_bottom_ratio;
        }
    }
};

TEST(Hydrostatic, TankStaysAtRest) {
    const sph::Scene sc = sph::loadScene(sph::testing::sourcePath("cases/hydrostatic_tank.toml"),
                                         {sph::parseOverride("output.times=[]")});
    TankWatch w;
    sph::run::Driver driver(sc);
    driver.run(w);
    const sph::Simulation& sim = driver.simulation();
    EXPECT_TRUE(w.crossed.empty()) << w.crossed;
    const double umax_early = w.umax_early, umax_late = w.umax_late, worst_ratio = w.worst_ratio;
    ASSERT_GT(w.ratio_n, 0);
    EXPECT_EQ(sim.lostCount(), 0u);
    const double mean_ratio = w.ratio_sum / w.ratio_n, spread = w.spread_sum / w.ratio_n;
    std::printf("hydrostatic tank: bottom p / (rho0 g H) over t = 1.5..2 s: mean %.4f, worst %.4f; "
                "spread (RMS of p - rho0 g depth over rho0 g H) %.4f; |u|max %.3f m/s "
                "(t <= 0.5 s), %.3f m/s (t >= 1.5 s)\n",
                mean_ratio, worst_ratio, spread, umax_early, umax_late);
    // Tolerance 1 % on the mean (accuracy near walls: measured +0.7 %): the reference is
    // incompressible, while the weakly compressible water's own hydrostatic pressure is higher
    // by g depth / (2 c0^2), 0.5 % at the bottom with c0 = 10 sqrt(g H). Walls in eq. (7) only
    // (+4.5 %) or fluid rows at an even spacing with hydrostatic densities (+1.9 %) fail it.
    // Worst row 3 %: the residual acoustic oscillation about the mean (measured within 1 %).
    EXPECT_NEAR(mean_ratio, 1.0, 0.01);
    EXPECT_NEAR(worst_ratio, 1.0, 0.03);
    // Spread below 3 % of rho0 g H (the same target; measured 0.5 %): speckle at the walls (eq. 7
    // alone: 2.1 %, with single particles far above that) raises it.
    EXPECT_LT(spread, 0.03);
    // Velocities decay: below 5 cm/s late, and well below the start-up transient.
    EXPECT_LT(umax_late, 0.05);
    EXPECT_LT(umax_late, 0.5 * umax_early);
}

} // namespace
