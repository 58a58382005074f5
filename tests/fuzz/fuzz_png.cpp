// libFuzzer target: sph::media::readPng on the bytes (written to a scratch file). Anything it
// cannot decode must be refused with sph::InputError (over the pixel limit) or sph::IoError; an
// image it decodes must be RGB or RGBA of the size it claims, and must come back unchanged
// through writePng and readPng.
#include "fuzz_support.hpp"
#include "sph/error.hpp"
#include "sph/media/png.hpp"

#include <cstddef>
#include <cstdint>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace sph;
    if (size > (1u << 20))
        return -1;
    const auto file = fuzz::scratchDir() / "in.png";
    fuzz::writeBytes(file, data, size);
    Image img;
    if (!fuzz::expectOnly<InputError, IoError>("readPng", [&] { img = media::readPng(file); }))
        return 0;
    if ((img.channels != 3 && img.channels != 4) || img.width <= 0 || img.height <= 0 ||
        img.pixels.size() != std::size_t(img.width) * std::size_t(img.height) * img.channels)
        fuzz::finding("readPng returned an image whose size and channels do not match");
    // Round trip, for images small enough to encode quickly.
    if (img.pixels.size() <= (std::size_t(1) << 22)) {
        const auto again = fuzz::scratchDir() / "again.png";
        media::writePng(again.string(), img);
        if (!(media::readPng(again.string()) == img))
            fuzz::finding("readPng(writePng(image)) differs from the image");
    }
    return 0;
}
