// Snapshot files: bitwise round trip and clear errors for damaged files.
#include "sph/atomic_file.hpp"
#include "sph/error.hpp"
#include "sph/snapshot_io.hpp"

#include <filesystem>
#include <gtest/gtest.h>

namespace {

sph::Snapshot sample() {
    sph::Snapshot s;
    s.case_name = "c";
    s.title = "title";
    s.time = 0.125;
    s.step = 77;
    s.resize(3);
    for (std::size_t i = 0; i < 3; ++i) {
        s.x[i] = 0.1 * double(i) + 1e-17;
        s.y[i] = 1.0 / 3.0 * double(i);
        s.p[i] = -5.5 * double(i);
        s.rho[i] = 1000.0 + double(i);
    }
    s.kind[2] = sph::ParticleKind::Boundary;
    return s;
}

TEST(SnapshotIo, RoundTripIsExact) {
    const auto dir = std::filesystem::temp_directory_path() / "sph_snap_test";
    std::filesystem::create_directories(dir);
    const auto s = sample();
    sph::writeSnapshot(dir / "a.sphsnap", s);
    const auto r = sph::readSnapshot(dir / "a.sphsnap");
    EXPECT_EQ(r.x, s.x);
    EXPECT_EQ(r.y, s.y);
    EXPECT_EQ(r.p, s.p);
    EXPECT_EQ(r.rho, s.rho);
    EXPECT_EQ(r.kind, s.kind);
    EXPECT_EQ(r.time, s.time);
    EXPECT_EQ(r.step, s.step);
    EXPECT_EQ(r.title, s.title);
    EXPECT_FALSE(std::filesystem::exists(dir / "a.sphsnap.tmp"));
}

TEST(SnapshotIo, TruncatedAndForeignFilesAreErrors) {
    const auto dir = std::filesystem::temp_directory_path() / "sph_snap_test";
    std::filesystem::create_directories(dir);
    sph::writeFileAtomic(dir / "bad.sphsnap", "not a snapshot");
    EXPECT_THROW(sph::readSnapshot(dir / "bad.sphsnap"), sph::IoError);
    EXPECT_THROW(sph::readSnapshot(dir), sph::IoError); // a directory
    EXPECT_THROW(sph::readSnapshot(dir / "missing.sphsnap"), sph::IoError);
    sph::writeSnapshot(dir / "b.sphsnap", sample());
    std::filesystem::resize_file(dir / "b.sphsnap", 100);
    try {
        sph::readSnapshot(dir / "b.sphsnap");
        FAIL() << "expected an error";
    } catch (const sph::IoError& e) {
        EXPECT_NE(std::string(e.what()).find("truncated"), std::string::npos) << e.what();
    }
}

} // namespace
