// AppendFile on a full disk: the error names the file and says the disk is full, whichever way
// the system reports it (a write refused with ENOSPC, as /dev/full refuses every write).
#include "sph/append_file.hpp"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <gtest/gtest.h>
#include <string>

namespace {

TEST(AppendFile, FullDiskSaysDiskFull) {
    ASSERT_TRUE(std::filesystem::exists("/dev/full")) << "Linux's /dev/full is needed here";
    try {
        sph::AppendFile f("/dev/full", "t,x\n");
        FAIL() << "a write to /dev/full was not refused";
    } catch (const sph::IoError& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("/dev/full"), std::string::npos) << what;
        EXPECT_NE(what.find("disk full"), std::string::npos) << what;
    }
}

TEST(AppendFile, OtherErrorsAsTheSystemSaysThem) {
    EXPECT_EQ(sph::writeFailure(EIO), std::strerror(EIO));
    EXPECT_EQ(sph::writeFailure(ENOSPC).rfind("disk full (", 0), 0u);
}

} // namespace
