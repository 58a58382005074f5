// libFuzzer target: sph::readSnapshot on the bytes (written to a scratch file). A damaged file
// must be refused with sph::IoError only; a file it accepts must be a valid snapshot, and writing
// it back must give the same bytes (the format stores every field, and refuses trailing bytes).
#include "fuzz_support.hpp"
#include "sph/error.hpp"
#include "sph/snapshot_io.hpp"

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <fstream>
#include <iterator>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace sph;
    if (size > (1u << 20)) // the seeds are a few kB; larger inputs only cost time
        return -1;
    const auto file = fuzz::scratchDir() / "in.sphsnap";
    fuzz::writeBytes(file, data, size);
    Snapshot s;
    if (!fuzz::expectOnly<IoError>("readSnapshot", [&] { s = readSnapshot(file); }))
        return 0;
    const std::size_t n = s.x.size();
    if (n == 0 || s.y.size() != n || s.u.size() != n || s.v.size() != n || s.p.size() != n ||
        s.rho.size() != n || s.kind.size() != n)
        fuzz::finding(
            "readSnapshot accepted a snapshot whose arrays differ in length or are empty");
    if (!std::isfinite(s.time) || !(s.dx > 0) || !(s.bounds.xmin < s.bounds.xmax) ||
        !(s.bounds.ymin < s.bounds.ymax))
        fuzz::finding("readSnapshot accepted a header it documents as damaged");
    const auto again = fuzz::scratchDir() / "again.sphsnap";
    writeSnapshot(again, s);
    std::ifstream in(again, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (bytes.size() != size || bytes.compare(0, size, reinterpret_cast<const char*>(data), size))
        fuzz::finding("writeSnapshot(readSnapshot(bytes)) is not the same bytes");
    return 0;
}
