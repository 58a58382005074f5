// Hydrostatic tank at rest for 2 s (reference: hydrostatics, p = rho0 g (H - y); a fluid at rest
// stays at rest). The tank is 0.5 m x 0.5 m of water in a closed box built like the cases' walls
// (boundary spacing dx/2, eq. 7 force), relaxed for 0.3 s like the cases.
#include "run_case.hpp"

#include <gtest/gtest.h>

namespace {

const std::string kTank = R"(
[case]
name = "tank"
[particles]
dx = 0.01
[time]
end = 2.0
relax = 0.3
[output]
metrics_interval = 0.05
[[fluid]]
min = [0.0, 0.0]
max = [0.5, 0.5]
[[wall]]
points = [[0.0, 0.6], [0.0, 0.0], [0.5, 0.0], [0.5, 0.6]]
)";

TEST(Hydrostatic, TankStaysAtRest) {
    const sph::Scene sc = sph::loadSceneFromString(kTank, "tank.toml");
    sph::Simulation sim(sc.solver, sc.particles, sc.domain, sc.name);
    sim.relax(sc.solver.time.relax, sc.solver.time.relax_tau);
    const double rho0 = sc.solver.physics.rho0, g = sc.solver.physics.gravity;
    double umax_early = 0, umax_late = 0, ratio_sum = 0;
    int ratio_n = 0;
    double worst_ratio = 1;
    for (int k = 1; k <= 40; ++k) {
        sim.advanceTo(0.05 * k);
        const auto& s = sim.particles();
        double surface = 0, umax = 0;
        for (std::size_t i = 0; i < s.n_fluid; ++i) {
            // No particle crosses a wall: every fluid particle stays inside the wall lines.
            ASSERT_GT(s.x[i], -0.005)
                << "particle " << i << " crossed the left wall at t = " << sim.time();
            ASSERT_LT(s.x[i], 0.505)
                << "particle " << i << " crossed the right wall at t = " << sim.time();
            ASSERT_GT(s.y[i], -0.005)
                << "particle " << i << " crossed the floor at t = " << sim.time();
            if (s.x[i] > 0.1 && s.x[i] < 0.4)
                surface = std::max(surface, s.y[i] + 0.005);
            umax = std::max(umax, std::hypot(s.u[i], s.v[i]));
        }
        if (sim.time() <= 0.5 + 1e-9)
            umax_early = std::max(umax_early, umax);
        if (sim.time() >= 1.5 - 1e-9) {
            umax_late = std::max(umax_late, umax);
            // Bottom pressure: the two lowest rows away from the side walls.
            double p = 0, y = 0;
            int n = 0;
            for (std::size_t i = 0; i < s.n_fluid; ++i)
                if (s.y[i] < 0.02 && s.x[i] > 0.1 && s.x[i] < 0.4) {
                    p += sim.pressure()[i];
                    y += s.y[i];
                    ++n;
                }
            const double ratio = (p / n) / (rho0 * g * (surface - y / n));
            ratio_sum += ratio;
            ++ratio_n;
            if (std::abs(ratio - 1) > std::abs(worst_ratio - 1))
                worst_ratio = ratio;
        }
    }
    EXPECT_EQ(sim.lostCount(), 0u);
    const double mean_ratio = ratio_sum / ratio_n;
    std::printf("hydrostatic tank: bottom p / (rho0 g H) over t = 1.5..2 s: mean %.3f, worst %.3f; "
                "|u|max %.3f m/s (t <= 0.5 s), %.3f m/s (t >= 1.5 s)\n",
                mean_ratio, worst_ratio, umax_early, umax_late);
    // Tolerance 10 %: a boundary-force wall carries the load through a compressed layer about one
    // spacing thick in which SPH pressure runs a few per cent above hydrostatic (measured 4-8 %),
    // plus the residual acoustic oscillation (+-3 %). A wall that leaks or carries the weight by
    // friction (boundary spacing dx: measured 0.58-1.73) fails it.
    EXPECT_NEAR(mean_ratio, 1.0, 0.10);
    EXPECT_NEAR(worst_ratio, 1.0, 0.15);
    // Velocities decay: below 5 cm/s late, and well below the start-up transient.
    EXPECT_LT(umax_late, 0.05);
    EXPECT_LT(umax_late, 0.5 * umax_early);
}

} // namespace
