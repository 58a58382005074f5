// libFuzzer target: sph::run::readCheckpoint on the bytes (written to a scratch file). A damaged
// checkpoint must be refused with sph::IoError only; one it accepts must hold consistent arrays,
// and writing it back must give the same bytes (the format stores every field and refuses
// trailing bytes; a version-01 or -02 file comes back as version 03 and then stays so), so a resume
// never starts from a state the file did not say.
#include "fuzz_support.hpp"
#include "sph/error.hpp"
#include "sph/run/checkpoint.hpp"

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace sph;
    if (size > (1u << 20)) // the seed is about 20 kB; larger inputs only cost time
        return -1;
    const auto file = fuzz::scratchDir() / "in.sphchk";
    fuzz::writeBytes(file, data, size);
    run::Checkpoint c;
    if (!fuzz::expectOnly<IoError>("readCheckpoint", [&] { c = run::readCheckpoint(file); }))
        return 0;
    const ParticleSet& p = c.state.particles;
    const std::size_t n = p.x.size();
    if (p.y.size() != n || p.u.size() != n || p.v.size() != n || p.rho.size() != n ||
        p.kind.size() != n || p.n_fluid > n)
        fuzz::finding("readCheckpoint accepted particle arrays of different lengths");
    if (!std::isfinite(c.state.time))
        fuzz::finding("readCheckpoint accepted a time that is not finite");
    const auto again = fuzz::scratchDir() / "again.sphchk";
    const auto bytesOf = [](const std::filesystem::path& f) {
        std::ifstream in(f, std::ios::binary);
        return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    };
    run::writeCheckpoint(again, c);
    const std::string bytes = bytesOf(again);
    // A version-01, -02 or -03 file is written back as version 04 (with a zero cost, zero waits
    // or no teams): that file must read back to the same bytes again; a version-04 file must be
    // written back as it was.
    if (size >= 8 &&
        (std::memcmp(data, "SPHCHK01", 8) == 0 || std::memcmp(data, "SPHCHK02", 8) == 0 ||
         std::memcmp(data, "SPHCHK03", 8) == 0)) {
        run::writeCheckpoint(again, run::readCheckpoint(again));
        if (bytesOf(again) != bytes)
            fuzz::finding("an older checkpoint written as version 04 does not read back");
    } else if (bytes.size() != size ||
               bytes.compare(0, size, reinterpret_cast<const char*>(data), size)) {
        fuzz::finding("writeCheckpoint(readCheckpoint(bytes)) is not the same bytes");
    }
    return 0;
}
