// Checkpoints (run/checkpoint.hpp): a simulation's state survives a write and a read bit for
// bit, and a simulation restored from it continues exactly as the one it was taken from
// (reference: the uninterrupted run itself). Damaged files are refused naming the file.
#include "sph/error.hpp"
#include "sph/run/checkpoint.hpp"
#include "sph/run/driver.hpp"
#include "sph/scene.hpp"

#include <cstring>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <iterator>

namespace fs = std::filesystem;

namespace {

bool sameBits(const std::vector<double>& a, const std::vector<double>& b) {
    return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

sph::Scene smallDam(double end) {
    return sph::loadScene(std::string(SPH_SOURCE_DIR) + "/cases/dam_break.toml",
                          {sph::parseOverride("particles.dx=0.04"),
                           sph::parseOverride("time.relax=0.02"),
                           sph::parseOverride("time.end=" + std::to_string(end)),
                           sph::parseOverride("output.times=[]")});
}

TEST(Checkpoint, RestoredRunContinuesBitwise) {
    const sph::Scene whole_sc = smallDam(0.1), half_sc = smallDam(0.05);
    sph::run::Driver whole(whole_sc);
    whole.run();
    sph::run::Driver first(half_sc);
    first.run();
    const fs::path file = fs::temp_directory_path() / "sph_checkpoint_test.sphchk";
    sph::run::writeCheckpoint(file, {"abc", first.simulation().state()});
    const auto back = sph::run::readCheckpoint(file);
    EXPECT_EQ(back.case_sha256, "abc");
    EXPECT_TRUE(sameBits(back.state.particles.x, first.simulation().particles().x));
    EXPECT_TRUE(sameBits(back.state.rates.ax, first.simulation().state().rates.ax));
    // A driver of the whole run, resumed from the half-way state: bitwise the whole run. It is
    // built as `sphmovie run` builds one, taking the scene's particles rather than copying
    // them (the scene keeps its counts).
    sph::Scene taken_sc = smallDam(0.1);
    sph::run::Driver second(taken_sc, std::move(taken_sc.particles));
    EXPECT_EQ(taken_sc.particles.size(), 0u);
    EXPECT_EQ(taken_sc.n_fluid_particles, whole.simulation().particles().n_fluid);
    second.resumeFrom(back.state);
    second.run();
    const auto &a = whole.simulation().particles(), &b = second.simulation().particles();
    EXPECT_TRUE(sameBits(a.x, b.x));
    EXPECT_TRUE(sameBits(a.y, b.y));
    EXPECT_TRUE(sameBits(a.u, b.u));
    EXPECT_TRUE(sameBits(a.rho, b.rho));
    EXPECT_EQ(whole.simulation().steps(), second.simulation().steps());
}

// After a leapfrog step the next step size comes from the maxima the step's kick took; a
// simulation restored from that state computes them afresh from its particles and rates: the
// same step, to the bit, limited by the same criterion.
TEST(Checkpoint, RestoredStepSizeIsTheSteppedOne) {
    const sph::Scene sc = smallDam(0.05);
    sph::run::Driver first(sc);
    first.run();
    sph::Scene taken_sc = smallDam(0.1);
    sph::run::Driver second(taken_sc, std::move(taken_sc.particles));
    second.resumeFrom(first.simulation().state());
    sph::StepLimit stepped = sph::StepLimit::Fixed, restored = sph::StepLimit::Fixed;
    const double dt = first.simulation().allowedDt(&stepped);
    const double dt_restored = second.simulation().allowedDt(&restored);
    EXPECT_EQ(std::memcmp(&dt, &dt_restored, sizeof dt), 0) << dt << " " << dt_restored;
    EXPECT_EQ(stepped, restored);
    EXPECT_NE(stepped, sph::StepLimit::Fixed);
}

TEST(Checkpoint, DamagedFilesAreRefused) {
    const fs::path file = fs::temp_directory_path() / "sph_checkpoint_bad.sphchk";
    EXPECT_THROW(sph::run::readCheckpoint(file.string() + ".missing"), sph::IoError);
    std::ofstream(file) << "not a checkpoint";
    EXPECT_THROW(sph::run::readCheckpoint(file), sph::IoError);
    const sph::Scene sc = smallDam(0.02);
    sph::run::Driver d(sc);
    d.run();
    sph::run::writeCheckpoint(file, {"x", d.simulation().state()});
    const auto full = fs::file_size(file);
    for (std::uintmax_t cut : {full - 1, full / 2, std::uintmax_t(20)}) {
        fs::resize_file(file, cut);
        try {
            sph::run::readCheckpoint(file);
            FAIL() << "a checkpoint cut at " << cut << " bytes was read";
        } catch (const sph::IoError& e) {
            EXPECT_NE(std::string(e.what()).find(file.string()), std::string::npos) << e.what();
        }
        sph::run::writeCheckpoint(file, {"x", d.simulation().state()});
    }
}

// The run's cost travels with its state (version 03), so a resumed run's run.json can total the
// whole run; a version-02 checkpoint (no thread waits: the same file without their block) still
// reads, as a run whose threads waited for nothing, and a version-01 one (no cost at all) as a
// run that cost nothing before it. A negative time is a damaged file.
TEST(Checkpoint, CarriesTheRunsCost) {
    const sph::Scene sc = smallDam(0.02);
    sph::run::Driver d(sc);
    d.run();
    sph::run::Checkpoint c{"sha", d.simulation().state()};
    c.cost.wall_s = 12.5;
    for (std::size_t p = 0; p < c.cost.solver.size(); ++p)
        c.cost.solver[p] = 0.25 * double(p + 1);
    for (std::size_t k = 0; k < c.cost.media.size(); ++k)
        c.cost.media[k] = 1.0 + double(k);
    for (std::size_t p = 0; p < c.cost.solver_wait.size(); ++p)
        c.cost.solver_wait[p] = 0.125 * double(p + 1);
    c.cost.steps_by_team = {0, 5819, 70};
    c.cost.governor_changes = 3;
    const fs::path file = fs::temp_directory_path() / "sph_checkpoint_cost.sphchk";
    sph::run::writeCheckpoint(file, c);
    const auto back = sph::run::readCheckpoint(file);
    EXPECT_EQ(back.cost.wall_s, 12.5);
    EXPECT_EQ(back.cost.solver, c.cost.solver);
    EXPECT_EQ(back.cost.media, c.cost.media);
    EXPECT_EQ(back.cost.solver_wait, c.cost.solver_wait);
    EXPECT_EQ(back.cost.steps_by_team, c.cost.steps_by_team);
    EXPECT_EQ(back.cost.governor_changes, 3);

    sph::run::RunCost sum = c.cost;
    sum += c.cost;
    EXPECT_EQ(sum.wall_s, 25.0);
    EXPECT_EQ(sum.media[5], 12.0);
    EXPECT_EQ(sum.solver_wait[7], 2.0);
    // Team sizes add element by element, a longer row extending a shorter one.
    sph::run::RunCost four;
    four.steps_by_team = {0, 1, 0, 0, 9};
    four.governor_changes = 1;
    sum += four;
    EXPECT_EQ(sum.steps_by_team, (std::vector<std::int64_t>{0, 11639, 140, 0, 9}));
    EXPECT_EQ(sum.governor_changes, 7);

    std::ifstream in(file, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), {});
    const std::size_t after_sha = bytes.find("sha") + 3;
    const std::size_t block2 = 8 + 4 + 8 * c.cost.solver.size() + 4 + 8 * c.cost.media.size();
    const std::size_t waits = 4 + 8 * c.cost.solver_wait.size();
    const std::size_t teams = 4 + 8 * c.cost.steps_by_team.size() + 8;
    // Version 03: magic ...03 and no teams after the waits.
    std::string v3 = bytes.substr(0, after_sha + block2 + waits) +
                     bytes.substr(after_sha + block2 + waits + teams);
    v3[7] = '3';
    const fs::path v3_file = fs::temp_directory_path() / "sph_checkpoint_v3.sphchk";
    std::ofstream(v3_file, std::ios::binary) << v3;
    const auto from_v3 = sph::run::readCheckpoint(v3_file);
    EXPECT_EQ(from_v3.cost.solver_wait, c.cost.solver_wait);
    EXPECT_TRUE(from_v3.cost.steps_by_team.empty());
    EXPECT_EQ(from_v3.cost.governor_changes, 0);
    EXPECT_EQ(from_v3.state.steps, d.simulation().steps());

    // Version 02: magic ...02 and no waits after the output stages.
    std::string v2 =
        bytes.substr(0, after_sha + block2) + bytes.substr(after_sha + block2 + waits + teams);
    v2[7] = '2';
    const fs::path older = fs::temp_directory_path() / "sph_checkpoint_v2.sphchk";
    std::ofstream(older, std::ios::binary) << v2;
    const auto from_v2 = sph::run::readCheckpoint(older);
    EXPECT_EQ(from_v2.cost.wall_s, 12.5);
    EXPECT_EQ(from_v2.cost.solver, c.cost.solver);
    EXPECT_EQ(from_v2.cost.media, c.cost.media);
    EXPECT_EQ(from_v2.cost.solver_wait, (std::array<double, sph::PhaseTimes::Count>{}));
    EXPECT_EQ(from_v2.state.steps, d.simulation().steps());

    // Version 01: magic ...01 and no cost block after the case hash's string.
    std::string v1 = bytes.substr(0, after_sha) + bytes.substr(after_sha + block2 + waits + teams);
    v1[7] = '1';
    const fs::path old = fs::temp_directory_path() / "sph_checkpoint_v1.sphchk";
    std::ofstream(old, std::ios::binary) << v1;
    const auto from_v1 = sph::run::readCheckpoint(old);
    EXPECT_EQ(from_v1.cost.wall_s, 0.0);
    EXPECT_EQ(from_v1.state.steps, d.simulation().steps());
    EXPECT_TRUE(sameBits(from_v1.state.particles.x, d.simulation().particles().x));

    // A team row longer than -j allows is a damaged file, refused before it is allocated.
    std::string long_row = bytes;
    const std::uint32_t huge = 1u << 30;
    std::memcpy(long_row.data() + after_sha + block2 + waits, &huge, 4);
    std::ofstream(file, std::ios::binary | std::ios::trunc) << long_row;
    EXPECT_THROW(sph::run::readCheckpoint(file), sph::IoError);

    c.cost.wall_s = -1;
    sph::run::writeCheckpoint(file, c);
    EXPECT_THROW(sph::run::readCheckpoint(file), sph::IoError);
}

} // namespace
