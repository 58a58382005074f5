// Walls and bodies with a prescribed motion: their particles sit exactly where the rigid state
// puts them (not integrated), the wall terms see the wall's velocity and acceleration (Galilean
// invariance: fluid moving with a wall feels what fluid at rest beside a wall at rest feels;
// Adami's g - a_wall), a resumed run is the uninterrupted one bit for bit, and the case keys
// refuse bad motions naming the file, key and fix.
#include "sph/case_settings.hpp"
#include "sph/error.hpp"
#include "sph/physics.hpp"
#include "sph/rates.hpp"
#include "sph/run/checkpoint.hpp"
#include "sph/run/driver.hpp"
#include "sph/run/gauge_readings.hpp"
#include "sph/scene.hpp"

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>

namespace fs = std::filesystem;

namespace {

bool sameBits(const std::vector<double>& a, const std::vector<double>& b) {
    return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

std::string tankCase(const std::string& motion, const std::string& extra = "") {
    return "[particles]\ndx = 0.02\n[time]\nend = 0.2\nrelax = 0.02\n[output]\ntimes = []\n"
           "frame_interval = 0\n[[fluid]]\nmin = [0.0, 0.0]\nmax = [0.5, 0.2]\n"
           "[[wall]]\npoints = [[0.0, 0.4], [0.0, 0.0], [0.5, 0.0], [0.5, 0.4], [0.0, 0.4]]\n" +
           motion + "\n" + extra;
}

sph::Scene load(const std::string& text, const std::vector<std::string>& sets = {}) {
    std::vector<sph::Override> ov;
    for (const auto& s : sets)
        ov.push_back(sph::parseOverride(s));
    return sph::loadSceneFromString(text, "moving.toml", ov);
}

std::string loadError(const std::string& text, const std::vector<std::string>& sets = {}) {
    try {
        load(text, sets);
    } catch (const sph::InputError& e) {
        return e.what();
    }
    return "";
}

TEST(MovingWalls, ParticlesSitExactlyWhereTheRigidStatePutsThem) {
    const sph::Scene sc = load(tankCase("motion = { kind = \"sine\", amplitude = [0.03, 0.01], "
                                        "period = 0.15, ramp = 0.05 }"));
    ASSERT_EQ(sc.moving_bodies.size(), 1u);
    EXPECT_EQ(sc.moving_bodies[0].particles.size(), sc.n_wall_particles);
    sph::run::Driver d(sc);
    d.run();
    const sph::Simulation& sim = d.simulation();
    ASSERT_GT(sim.time(), 0.19);
    const sph::motion::MovingBody& b = sim.bodies()[0];
    const sph::motion::RigidState st = b.motion.at(sim.time());
    ASSERT_GT(std::abs(st.displacement.x), 1e-3); // it has moved
    for (std::size_t k = 0; k < b.particles.size(); ++k) {
        const auto p = st.position(b.case_positions[k]);
        const auto v = st.pointVelocity(p);
        const std::size_t i = b.particles[k];
        EXPECT_EQ(sim.storedParticles().x[i], p.x);
        EXPECT_EQ(sim.storedParticles().y[i], p.y);
        EXPECT_EQ(sim.storedParticles().u[i], v.x);
        EXPECT_EQ(sim.storedParticles().v[i], v.y);
    }
    // The snapshot draws the walls where they are.
    const sph::Snapshot snap = sim.snapshot();
    std::size_t found = 0;
    for (std::size_t k = 0; k < snap.size(); ++k)
        if (snap.id[k] == static_cast<std::int64_t>(b.particles[0])) {
            EXPECT_EQ(snap.x[k], st.position(b.case_positions[0]).x);
            ++found;
        }
    EXPECT_EQ(found, 1u) << "the body's first particle is in the snapshot once";
}

/// A fluid block over a floor of boundary particles, every particle moving at (U, V): the rates
/// are those of the same block at rest over a floor at rest (the wall terms take the velocity
/// relative to the wall; the pair terms, relative velocities).
TEST(MovingWalls, FluidMovingWithItsWallFeelsWhatFluidAtRestFeels) {
    sph::CaseSettings st = sph::defaultSettings(0.1);
    sph::SolverConfig cfg = st.solver;
    cfg.physics.wall_model = sph::WallModel::Adami;
    const double dx = cfg.dx, bs = cfg.boundary_spacing;
    sph::ParticleSet s;
    const int nx = 20, ny = 8;
    for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i) {
            s.x.push_back((i + 0.5) * dx);
            s.y.push_back((j + 0.5) * dx);
            s.rho.push_back(cfg.physics.rho0 * (1.0 + 1e-4 * ((i * 7 + j * 3) % 5)));
        }
    s.n_fluid = s.x.size();
    for (double x = -3 * bs; x <= nx * dx + 3 * bs; x += bs)
        for (int layer = 0; layer < 3; ++layer) {
            s.x.push_back(x);
            s.y.push_back(-(layer + 0.5) * bs);
            s.rho.push_back(cfg.physics.rho0);
        }
    const std::size_t n = s.x.size();
    s.u.assign(n, 0.0);
    s.v.assign(n, 0.0);
    s.e.assign(n, 0.0);
    s.kind.assign(n, sph::ParticleKind::Boundary);
    std::fill(s.kind.begin(), s.kind.begin() + static_cast<std::ptrdiff_t>(s.n_fluid),
              sph::ParticleKind::Fluid);
    s.lost.assign(n, 0);
    s.gate.assign(n, 0);
    // A small disturbance of the fluid's velocities, the same in both frames.
    for (std::size_t i = 0; i < s.n_fluid; ++i) {
        s.u[i] = 0.01 * std::sin(double(i));
        s.v[i] = 0.01 * std::cos(double(i));
    }
    const sph::Bounds box{-0.2, -0.2, 0.6, 0.4};
    sph::RateEvaluator at_rest(cfg, s, box);
    sph::Rates r0;
    at_rest.evaluate(s, r0);

    sph::ParticleSet m = s;
    const double U = 0.7, V = -0.3;
    for (std::size_t i = 0; i < n; ++i) {
        m.u[i] += U;
        m.v[i] += V;
    }
    sph::RateEvaluator moving(cfg, m, box);
    moving.setMovingBoundary(m);
    sph::Rates r1;
    moving.evaluate(m, r1);
    double drho_scale = 0, a_scale = 0;
    for (std::size_t i = 0; i < s.n_fluid; ++i) {
        drho_scale = std::max(drho_scale, std::abs(r0.drho[i]));
        a_scale = std::max(a_scale, std::hypot(r0.ax[i], r0.ay[i]));
    }
    ASSERT_GT(drho_scale, 0.0);
    for (std::size_t i = 0; i < s.n_fluid; ++i) {
        // The same sums but for rounding: the moving wall's pressure summand groups
        // rho (g . r) differently, and u_i - u_w is rounded.
        EXPECT_NEAR(r1.drho[i], r0.drho[i], 1e-9 * drho_scale) << i;
        EXPECT_NEAR(r1.ax[i], r0.ax[i], 1e-9 * a_scale) << i;
        EXPECT_NEAR(r1.ay[i], r0.ay[i], 1e-9 * a_scale) << i;
    }
}

TEST(MovingWalls, AdamiPressureCarriesGravityMinusTheWallsAcceleration) {
    // (p_f + rho_f (g - a_w) . r_wf) W: at rest the static summand; a wall accelerating up at g
    // below the fluid doubles the hydrostatic head; one in free fall (a_w = g) has none.
    const double p = 1000, rho = 1001, g = 9.81, ry = -0.02, W = 2.0;
    EXPECT_NEAR(sph::movingWallPressureSummand(p, rho, 0.0, -g, 0.0, ry, W),
                sph::wallPressureSummand(p, rho, g, ry, W), 1e-9);
    EXPECT_NEAR(sph::movingWallPressureSummand(p, rho, 0.0, -g - g, 0.0, ry, W),
                (p + 2 * rho * g * 0.02) * W, 1e-9);
    EXPECT_DOUBLE_EQ(sph::movingWallPressureSummand(p, rho, 0.0, 0.0, 0.0, ry, W), p * W);
    // A side wall 0.02 m behind the fluid (r_wf_x = -0.02) of a tank accelerating at a_x:
    // g - a = (-a_x, -g), so the wall sees rho a_x 0.02 more: the fluid presses on it.
    const double ax = 2.0;
    EXPECT_NEAR(sph::movingWallPressureSummand(p, rho, -ax, -g, -0.02, 0.0, W),
                (p + rho * ax * 0.02) * W, 1e-9);
}

sph::Scene fastTank(double end) {
    return load(tankCase("motion = { kind = \"accelerate\", acceleration = [5.0, 1.0], ramp = "
                         "0.05 }"),
                {"time.end=" + std::to_string(end)});
}

TEST(MovingWalls, ResumedRunIsTheUninterruptedOneBitForBit) {
    // The tank travels ~0.2 m in 0.3 s, ~15 times the Verlet skin: the list and the wall pairs
    // are rebuilt for the walls' sake many times, across the checkpoint too.
    const sph::Scene whole_sc = fastTank(0.3), half_sc = fastTank(0.15);
    sph::run::Driver whole(whole_sc);
    whole.run();
    sph::run::Driver first(half_sc);
    first.run();
    const fs::path file = fs::temp_directory_path() / "sph_moving_checkpoint_test.sphchk";
    sph::run::writeCheckpoint(file, {"abc", first.simulation().state()});
    const auto back = sph::run::readCheckpoint(file);
    EXPECT_FALSE(back.state.evaluator.wall_x0.empty());
    sph::Scene taken_sc = fastTank(0.3);
    sph::run::Driver second(taken_sc, std::move(taken_sc.particles));
    second.resumeFrom(back.state);
    second.run();
    const auto &a = whole.simulation().particles(), &b = second.simulation().particles();
    EXPECT_GT(whole.simulation().neighbourBuilds(), 10u);
    EXPECT_TRUE(sameBits(a.x, b.x));
    EXPECT_TRUE(sameBits(a.y, b.y));
    EXPECT_TRUE(sameBits(a.u, b.u));
    EXPECT_TRUE(sameBits(a.rho, b.rho));
    EXPECT_EQ(whole.simulation().steps(), second.simulation().steps());
    fs::remove(file);
}

TEST(MovingWalls, BadMotionsAreRefusedNamingTheKeyAndTheFix) {
    const auto err = [](const std::string& motion, const std::vector<std::string>& sets = {}) {
        return loadError(tankCase(motion), sets);
    };
    // A negative period: the key's range.
    std::string e = err("motion = { kind = \"sine\", amplitude = [0.01, 0.0], period = -1.0 }");
    EXPECT_NE(e.find("moving.toml:"), std::string::npos) << e;
    EXPECT_NE(e.find("wall.0.motion.period = -1"), std::string::npos) << e;
    EXPECT_NE(e.find("> 0"), std::string::npos) << e;
    // A key the kind does not take.
    e = err("motion = { kind = \"linear\", velocity = [0.1, 0.0], period = 1.0 }");
    EXPECT_NE(e.find("wall.0.motion.period does not apply to kind = \"linear\""), std::string::npos)
        << e;
    // A missing key.
    e = err("motion = { kind = \"accelerate\" }");
    EXPECT_NE(e.find("needs 'acceleration'"), std::string::npos) << e;
    // A misspelt key, with the nearest one.
    e = err("motion = { kind = \"sine\", amplitde = [0.01, 0.0], period = 1.0 }");
    EXPECT_NE(e.find("did you mean 'amplitude'"), std::string::npos) << e;
    // A rotation's amplitude is one angle; a sine's a vector.
    e = err("motion = { kind = \"sine\", amplitude = 0.01, period = 1.0 }");
    EXPECT_NE(e.find("[0.01, 0.0]"), std::string::npos) << e;
    // --set reaches a motion key, and is named.
    e = err("motion = { kind = \"sine\", amplitude = [0.01, 0.0], period = 1.0 }",
            {"wall.0.motion.period=0"});
    EXPECT_NE(e.find("--set wall.0.motion.period=0"), std::string::npos) << e;
    // Ramps longer than the motion they shape.
    e = err("motion = { kind = \"linear\", velocity = [0.1, 0.0], stop = 0.1, ramp = 0.1 }");
    EXPECT_NE(e.find("ramp"), std::string::npos) << e;
}

TEST(MovingWalls, MotionTablesAreReadAndCheckedRelativeToTheCaseFile) {
    const fs::path dir = fs::temp_directory_path() / "sph_motion_table_test";
    fs::create_directories(dir);
    const auto write = [&](const char* name, const char* text) {
        std::ofstream(dir / name) << text;
    };
    write("ok.csv", "t,x,y,angle\n0,0,0,0\n0.1,0.01,0,0\n0.2,0.0,0,0\n");
    write("back.csv", "t,x,y,angle\n0,0,0,0\n0.2,0.01,0,0\n0.1,0.0,0,0\n");
    write("nan.csv", "0,0,0,0\n0.1,nan,0,0\n");
    const auto caseIn = [&](const char* csv) {
        const fs::path p = dir / "case.toml";
        std::ofstream(p) << tankCase(std::string("motion = { kind = \"table\", file = \"") + csv +
                                     "\" }");
        return p;
    };
    const sph::Scene sc = sph::loadScene(caseIn("ok.csv"));
    ASSERT_EQ(sc.moving_bodies.size(), 1u);
    EXPECT_NEAR(sc.moving_bodies[0].motion.at(0.1).displacement.x, 0.01, 1e-15);
    // The effective settings name the file absolutely: a run directory's case.toml finds it.
    const std::string abs = fs::absolute(dir / "ok.csv").lexically_normal().string();
    EXPECT_NE(sc.effective_toml.find(abs), std::string::npos) << sc.effective_toml;
    const auto error = [&](const char* csv) {
        try {
            sph::loadScene(caseIn(csv));
        } catch (const sph::InputError& e) {
            return std::string(e.what());
        }
        return std::string();
    };
    std::string e = error("back.csv");
    EXPECT_NE(e.find("case.toml:"), std::string::npos) << e;
    EXPECT_NE(e.find("strictly increasing t"), std::string::npos) << e;
    e = error("nan.csv");
    EXPECT_NE(e.find("not a finite number"), std::string::npos) << e;
    e = error("missing.csv");
    EXPECT_NE(e.find("no such file"), std::string::npos) << e;
    fs::remove_all(dir);
}

TEST(MovingWalls, BodiesLeavingTheDomainOrCrossingAnotherAreRefused) {
    // A paddle inside a fixed tank, pushed through its right wall.
    const std::string tank =
        "[particles]\ndx = 0.02\n[time]\nend = 2.0\n[output]\ntimes = []\n"
        "[[fluid]]\nmin = [0.0, 0.0]\nmax = [0.3, 0.2]\n"
        "[[wall]]\npoints = [[0.0, 0.4], [0.0, 0.0], [1.0, 0.0], [1.0, 0.4]]\n";
    std::string e = loadError(tank + "[[wall]]\npoints = [[0.5, 0.0], [0.5, 0.3]]\n"
                                     "motion = { kind = \"linear\", velocity = [0.5, 0.0] }\n");
    EXPECT_NE(e.find("wall.1 leaves the domain through its right side"), std::string::npos) << e;
    // Within the tank it may go where it likes.
    EXPECT_EQ(loadError(tank + "[[wall]]\npoints = [[0.5, 0.0], [0.5, 0.3]]\n"
                               "motion = { kind = \"linear\", velocity = [0.1, 0.0] }\n"),
              "");
    // A flap turning through an obstacle.
    e = loadError(tank + "[[wall]]\npoints = [[0.6, 0.0], [0.6, 0.2]]\n"
                         "motion = { kind = \"rotate\", centre = [0.6, 0.0], amplitude = 60.0, "
                         "period = 1.0 }\n"
                         "[[obstacle]]\nvertices = [[0.7, 0.05], [0.75, 0.05], [0.75, 0.1]]\n");
    EXPECT_NE(e.find("wall.1 moves through obstacle.0"), std::string::npos) << e;
    // A gauge rides only on a moving body.
    e = loadError(tank + "[[gauge]]\nname = \"p\"\nkind = \"pressure\"\npoint = [0.1, 0.05]\n"
                         "body = \"wall.0\"\n");
    EXPECT_NE(e.find("gauge.0.body = \"wall.0\" is not a moving body"), std::string::npos) << e;
}

TEST(MovingWalls, GaugesOnABodyAreWhereItHasTakenThem) {
    const sph::Scene sc =
        load(tankCase("motion = { kind = \"linear\", velocity = [0.1, 0.02] }",
                      "[[gauge]]\nname = \"p\"\nkind = \"pressure\"\npoint = [0.1, 0.05]\n"
                      "body = \"wall.0\"\n[[gauge]]\nname = \"q\"\nkind = \"pressure\"\n"
                      "point = [0.2, 0.05]\n"));
    ASSERT_EQ(sc.gauges.size(), 2u);
    EXPECT_EQ(sc.gauges[0].body, 0);
    EXPECT_EQ(sc.gauges[1].body, -1);
    const auto at = sph::run::gaugesAt(sc.gauges, sc.moving_bodies, 0.5);
    EXPECT_NEAR(at[0].x, 0.1 + 0.05, 1e-15); // the readings' and the markers' place
    EXPECT_NEAR(at[0].y, 0.05 + 0.01, 1e-15);
    EXPECT_EQ(at[1].x, 0.2);
    EXPECT_EQ(at[1].y, 0.05);
}

TEST(MovingWalls, CheckReportsTravelAndWarnsOfAFastWall) {
    // A tank shaken 1 cm at 2 Hz: at most 2 pi 0.01 / 0.5 = 0.13 m/s, 0.01 c0.
    const sph::Scene slow = load(tankCase("motion = { kind = \"sine\", amplitude = [0.01, 0.0], "
                                          "period = 0.5 }"));
    ASSERT_EQ(slow.motion_lines.size(), 1u);
    EXPECT_NE(slow.motion_lines[0].find("wall.0 (sine)"), std::string::npos);
    EXPECT_NE(slow.motion_lines[0].find("speed at most 0.1257 m/s"), std::string::npos)
        << slow.motion_lines[0];
    for (const auto& n : slow.notes)
        EXPECT_EQ(n.find("0.1 c0"), std::string::npos) << n;
    const sph::Scene fast = load(tankCase("motion = { kind = \"linear\", velocity = [3.0, 0.0] }"));
    bool warned = false;
    for (const auto& n : fast.notes)
        warned |= n.find("faster than 0.1 c0") != std::string::npos;
    EXPECT_TRUE(warned);
}

} // namespace
