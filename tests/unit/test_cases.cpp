// Case loading: particle counts of the shipped cases, and the error messages a user sees.
#include "sph/error.hpp"
#include "sph/scene.hpp"

#include <gtest/gtest.h>

namespace {

const std::string kCases = std::string(SPH_SOURCE_DIR) + "/cases/";

std::string errorOf(const std::string& toml, std::vector<sph::Override> ov = {}) {
    try {
        sph::loadSceneFromString(toml, "test.toml", ov);
    } catch (const sph::InputError& e) {
        return e.what();
    }
    return "(no error)";
}

const std::string kMinimal = R"(
[case]
name = "mini"
[[fluid]]
min = [0.0, 0.0]
max = [0.1, 0.1]
[[wall]]
points = [[0.0, 0.2], [0.0, 0.0], [0.2, 0.0]]
)";

TEST(Cases, DamBreakCounts) {
    const auto sc = sph::loadScene(kCases + "dam_break.toml");
    EXPECT_EQ(sc.particles.n_fluid, 2500u); // 50 x 50 at dx = 0.01
    EXPECT_GT(sc.n_obstacle_particles, 15u);
    EXPECT_EQ(sc.reference_boundary, 266);
    EXPECT_NEAR(sc.solver.physics.c0, 10 * std::sqrt(9.81 * 0.5), 1e-12);
}

TEST(Cases, BoreCounts) {
    const auto sc = sph::loadScene(kCases + "bore.toml");
    EXPECT_EQ(sc.particles.n_fluid, 5590u); // 40 x 100 + 159 x 10 (a column left for the gate)
    EXPECT_EQ(sc.reference_boundary, 565);
}

TEST(Cases, HydrostaticStart) {
    const auto sc = sph::loadSceneFromString(kMinimal, "mini.toml");
    // Bottom row at y = dx/2 below a 0.1 m surface: p = rho0 g (0.1 - 0.005).
    const double c0 = sc.solver.physics.c0;
    EXPECT_NEAR(sc.particles.rho[0], 1000.0 + 1000.0 * 9.81 * 0.095 / (c0 * c0), 1e-9);
}

TEST(Cases, UnknownKeyNamesFileLineAndNearest) {
    const std::string msg = errorOf(kMinimal + "[physics]\nalpah = 0.1\n");
    EXPECT_NE(msg.find("test.toml:10"), std::string::npos) << msg;
    EXPECT_NE(msg.find("alpah"), std::string::npos) << msg;
    EXPECT_NE(msg.find("did you mean 'alpha'"), std::string::npos) << msg;
}

TEST(Cases, UnknownTableNamesNearest) {
    const std::string msg = errorOf(kMinimal + "[physic]\nalpha = 0.1\n");
    EXPECT_NE(msg.find("did you mean 'physics'"), std::string::npos) << msg;
}

TEST(Cases, WrongTypeIsAnError) {
    const std::string msg = errorOf(kMinimal + "[physics]\nalpha = \"big\"\n");
    EXPECT_NE(msg.find("physics.alpha"), std::string::npos) << msg;
    EXPECT_NE(msg.find("must be a number"), std::string::npos) << msg;
}

TEST(Cases, OutOfRangeNamesTheRange) {
    const std::string msg = errorOf(kMinimal + "[particles]\ndx = -0.01\n");
    EXPECT_NE(msg.find("particles.dx = -0.01 is out of range"), std::string::npos) << msg;
    EXPECT_NE(msg.find("> 0"), std::string::npos) << msg;
}

TEST(Cases, BadChoiceListsAllowedValues) {
    const std::string msg = errorOf(kMinimal + "[physics]\nkernel = \"wendland\"\n");
    EXPECT_NE(msg.find("cubic_spline, wendland_c2"), std::string::npos) << msg;
    EXPECT_NE(msg.find("did you mean \"wendland_c2\""), std::string::npos) << msg;
}

TEST(Cases, OverridesApplyWithTheSameChecks) {
    const auto sc = sph::loadSceneFromString(
        kMinimal, "mini.toml",
        {sph::parseOverride("physics.alpha=0.05"), sph::parseOverride("render.colormap=grey")});
    EXPECT_DOUBLE_EQ(sc.solver.physics.alpha, 0.05);
    EXPECT_EQ(sc.render.colormap, "grey");
    const std::string bad = errorOf(kMinimal, {sph::parseOverride("physics.alhpa=0.05")});
    EXPECT_NE(bad.find("--set physics.alhpa=0.05"), std::string::npos) << bad;
    EXPECT_NE(bad.find("did you mean 'physics.alpha'"), std::string::npos) << bad;
    const std::string range = errorOf(kMinimal, {sph::parseOverride("time.cfl=5")});
    EXPECT_NE(range.find("--set time.cfl=5"), std::string::npos) << range;
    EXPECT_NE(range.find("out of range"), std::string::npos) << range;
    const std::string type = errorOf(kMinimal, {sph::parseOverride("physics.alpha=abc")});
    EXPECT_NE(type.find("must be a number"), std::string::npos) << type;
}

TEST(Cases, ArrayEntriesCanBeOverridden) {
    const auto sc = sph::loadSceneFromString(kMinimal, "mini.toml",
                                             {sph::parseOverride("fluid.0.max=[0.2, 0.1]")});
    EXPECT_EQ(sc.particles.n_fluid, 200u);
    const std::string msg = errorOf(kMinimal, {sph::parseOverride("fluid.3.max=[0.2, 0.1]")});
    EXPECT_NE(msg.find("1 [[fluid]] entries"), std::string::npos) << msg;
}

TEST(Cases, FluidNotOnTheLattice) {
    const std::string msg = errorOf(R"(
[[fluid]]
min = [0.0, 0.0]
max = [0.105, 0.1]
)");
    EXPECT_NE(msg.find("not a whole number of particles.dx"), std::string::npos) << msg;
}

TEST(Cases, FluidOverlappingAWall) {
    const std::string msg = errorOf(R"(
[[fluid]]
min = [0.0, 0.0]
max = [0.1, 0.1]
[[wall]]
points = [[0.01, 0.2], [0.01, 0.0]]
)");
    EXPECT_NE(msg.find("overlaps"), std::string::npos) << msg;
}

TEST(Cases, SyntaxErrorHasLineAndColumn) {
    const std::string msg = errorOf("[physics\nalpha = 1\n");
    EXPECT_NE(msg.find("test.toml:1:"), std::string::npos) << msg;
    EXPECT_NE(msg.find("TOML syntax error"), std::string::npos) << msg;
}

TEST(Cases, SizesThatWouldExhaustMemoryAreRefused) {
    // Limits: 2e7 particles per block or wall, 1e6 output events (see loader.cpp).
    EXPECT_NE(errorOf(kMinimal, {sph::parseOverride("wall.0.spacing=1e-9")})
                  .find("would need more than 2e+07 particles"),
              std::string::npos);
    EXPECT_NE(errorOf(kMinimal, {sph::parseOverride("output.frame_interval=1e-9")})
                  .find("at most 1e+06 are allowed"),
              std::string::npos);
    EXPECT_NE(errorOf(kMinimal, {sph::parseOverride("fluid.0.max=[5000.0, 5000.0]")})
                  .find("more than 2e+07 is not supported"),
              std::string::npos);
}

TEST(Cases, SoundSpeedThatCannotHoldTheStartIsRefused) {
    // The minimal case holds 0.1 m of water: with c0 = 1 m/s the bottom row's hydrostatic
    // density is rho0 + rho0 g (0.095 m) / c0^2 = 1932 kg/m^3, far beyond the 25 % guard.
    const std::string msg = errorOf(kMinimal, {sph::parseOverride("physics.c0=1")});
    EXPECT_NE(msg.find("physics.c0 = 1 m/s is too small"), std::string::npos) << msg;
    const std::string nog = errorOf(kMinimal, {sph::parseOverride("physics.gravity=0")});
    EXPECT_NE(nog.find("physics.c0 cannot be derived"), std::string::npos) << nog;
}

TEST(Cases, ArrayEntriesAreRangeChecked) {
    const std::string msg = errorOf(kMinimal, {sph::parseOverride("wall.0.spacing=-1")});
    EXPECT_NE(msg.find("wall.0.spacing = -1 is out of range"), std::string::npos) << msg;
}

TEST(Cases, MissingFile) {
    EXPECT_THROW(sph::loadScene("/nonexistent/case.toml"), sph::InputError);
}

} // namespace
