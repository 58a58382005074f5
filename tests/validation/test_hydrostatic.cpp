// Hydrostatic tank at rest for 2 s (reference: hydrostatics, p = rho0 g (H - y); a fluid at rest
// stays at rest). The tank is 0.5 m x 0.5 m of water in a closed box built like the cases' walls
// (boundary spacing dx/2, eq. 7 force), relaxed for 0.3 s like the cases.
#include "run_case.hpp"

#include <fmt/format.h>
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

/// Checks the tank at every metrics row (every 0.05 s) of the driver's run.
struct TankWatch : sph::run::RunSink {
    double rho0, g;
    double umax_early = 0, umax_late = 0, ratio_sum = 0, worst_ratio = 1;
    int ratio_n = 0;
    std::string crossed; ///< the first wall crossing seen, if any
    TankWatch(double rho, double grav) : rho0(rho), g(grav) {}
    void metrics(const sph::Simulation& sim, const sph::Metrics&) override {
        const auto& s = sim.particles();
        double surface = 0, umax = 0;
        for (std::size_t i = 0; i < s.n_fluid; ++i) {
            // No particle crosses a wall: every fluid particle stays inside the wall lines.
            if (crossed.empty() && (s.x[i] <= -0.005 || s.x[i] >= 0.505 || s.y[i] <= -0.005))
                crossed = fmt::format("particle {} crossed a wall at ({:.4f}, {:.4f}) m, t = {} s",
                                      i, s.x[i], s.y[i], sim.time());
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
};

TEST(Hydrostatic, TankStaysAtRest) {
    const sph::Scene sc = sph::loadSceneFromString(kTank, "tank.toml");
    TankWatch w(sc.solver.physics.rho0, sc.solver.physics.gravity);
    sph::run::Driver driver(sc);
    driver.run(w);
    const sph::Simulation& sim = driver.simulation();
    EXPECT_TRUE(w.crossed.empty()) << w.crossed;
    const double umax_early = w.umax_early, umax_late = w.umax_late, worst_ratio = w.worst_ratio;
    ASSERT_GT(w.ratio_n, 0);
    EXPECT_EQ(sim.lostCount(), 0u);
    const double mean_ratio = w.ratio_sum / w.ratio_n;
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
