// Bore into a still pond at dx = 0.01 m (cases/bore.toml) against Stoker's wet-bed dam-break
// solution for h0 = 1.0 m, h1 = 0.1 m (sph::analytic::solveStoker): bore speed 3.105 m/s and
// intermediate depth 0.396 m (0.296 m above the pond). The paper's own figures (a bore about
// 0.28 m high moving at about 4.1 m/s) are printed beside them.
#include "run_case.hpp"
#include "sph/analytic.hpp"
#include "sph/run/errors.hpp"

#include <cmath>

#include <gtest/gtest.h>

namespace {

TEST(Bore, HeightAndSpeedAgainstStoker) {
    const auto run =
        sph::testing::runCase("cases/bore.toml", {sph::parseOverride("output.times=[]")});
    const auto st = sph::analytic::solveStoker(1.0, 0.1, run.scene.solver.physics.gravity, 0.4);
    EXPECT_EQ(run.lost, 0u);

    // Speed: least-squares slope of bore_x(t) over 0.3..0.5 s, once the bore has formed and
    // before it reaches the far wall (Stoker: t ~ 0.515 s); height: mean over 0.35..0.5 s. The
    // same numbers sphmovie writes into run.json ("errors") and sweeps tabulate.
    double err_speed = NAN, err_height = NAN;
    for (const auto& e : sph::run::errorMetrics(run.scene, run.scene.particles, run.rows)) {
        if (e.name == "err_bore_speed")
            err_speed = e.value;
        if (e.name == "err_bore_height")
            err_height = e.value;
    }
    ASSERT_TRUE(std::isfinite(err_speed) && std::isfinite(err_height))
        << "the run does not cover the 0.3..0.5 s window";
    const double stoker_height = st.h2 - st.h1;
    const double speed = st.bore_speed * (1 + err_speed), height = stoker_height * (1 + err_height);
    std::printf("bore: speed %.3f m/s (Stoker %.3f, %+.1f %%; paper 4.1, %+.1f %%), height %.3f m "
                "(Stoker %.3f, %+.1f %%; paper 0.28, %+.1f %%)\n",
                speed, st.bore_speed, 100 * (speed / st.bore_speed - 1), 100 * (speed / 4.1 - 1),
                height, stoker_height, 100 * (height / stoker_height - 1),
                100 * (height / 0.28 - 1));
    std::printf("bore: Stoker's characteristic speed u2 + c2 = %.3f m/s (the paper's 4.1 m/s is "
                "%+.1f %% from it)\n",
                st.u2 + st.c2, 100 * (4.1 / (st.u2 + st.c2) - 1));
    // Speed tolerance 10 %: Stoker is inviscid shallow-water theory; the SPH bore is a plunging
    // breaker whose toe is resolved to dx over a 0.2 s fit window (dx / 0.2 s = 0.05 m/s, 2 %),
    // and the finite gate-opening of a particle column adds a few per cent. The paper's 4.1 m/s
    // (+32 %) would fail it.
    EXPECT_NEAR(speed / st.bore_speed, 1.0, 0.10);
    // Height tolerance 20 %: the surface behind an SPH breaker is rough on the scale of dx
    // (0.01 m = 3 % of the height) and the plateau is still forming at 0.35 s.
    EXPECT_NEAR(height / stoker_height, 1.0, 0.20);
}

} // namespace
