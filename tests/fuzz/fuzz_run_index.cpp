// libFuzzer target: sph::run::readSnapshotIndex on a scratch run directory whose
// snapshots/index.csv holds the bytes. A malformed index must be refused with sph::IoError only;
// every entry it accepts must name a plain file inside snapshots/ and hold a finite time.
#include "fuzz_support.hpp"
#include "sph/error.hpp"
#include "sph/run/run_directory.hpp"

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace sph;
    if (size > (1u << 20))
        return -1;
    static const auto run_dir = [] {
        const auto d = fuzz::scratchDir() / "run";
        std::filesystem::create_directories(d / "snapshots");
        return d;
    }();
    fuzz::writeBytes(run::RunFiles{run_dir}.index(), data, size);
    std::vector<run::IndexEntry> index;
    if (!fuzz::expectOnly<IoError>("readSnapshotIndex",
                                   [&] { index = run::readSnapshotIndex(run_dir); }))
        return 0;
    for (const auto& e : index) {
        const std::filesystem::path name(e.file);
        if (e.file.empty() || name.has_parent_path() || name.filename() != name || e.file == "." ||
            e.file == ".." || e.file.find('/') != std::string::npos)
            fuzz::finding("readSnapshotIndex accepted the snapshot name '" + e.file +
                          "', which is not a plain file name inside snapshots/");
        if (!std::isfinite(e.t))
            fuzz::finding("readSnapshotIndex accepted a time that is not finite");
    }
    return 0;
}
