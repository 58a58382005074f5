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
    EXPECT_TRUE(sameBits(back.state.rates.ax, first.simulation().rates().ax));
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

} // namespace
