#pragma once
// A value-type 8-bit image: the renderer produces it, media/ saves, compares and encodes it.
#include <cstddef>
#include <cstdint>
#include <vector>

namespace sph {

struct Image {
    int width = 0;
    int height = 0;
    int channels = 3;                 ///< 3 = RGB, 4 = RGBA
    std::vector<std::uint8_t> pixels; ///< row-major, top row first, `channels` bytes per pixel

    Image() = default;
    Image(int w, int h, int c = 3, std::uint8_t fill = 0)
        : width(w), height(h), channels(c),
          pixels(static_cast<std::size_t>(w) * static_cast<std::size_t>(h) * c, fill) {}

    std::uint8_t* at(int px, int py) {
        return pixels.data() + (static_cast<std::size_t>(py) * width + px) * channels;
    }
    const std::uint8_t* at(int px, int py) const {
        return pixels.data() + (static_cast<std::size_t>(py) * width + px) * channels;
    }
    bool empty() const { return pixels.empty(); }
    bool operator==(const Image&) const = default;
};

/// A borrowed frame in cairo's RGB24 layout: per pixel one native-endian std::uint32_t
/// 0xXXRRGGBB (the top byte unused; bytes B, G, R, X on little-endian), rows top first, `stride`
/// bytes apart. The renderer draws its frames in this layout (GL reads back into it, cairo draws
/// the overlays on it in place) and the video writer converts it to YUV directly, so a movie
/// frame is never repacked into RGB. Valid as long as its owner says.
struct XrgbFrame {
    const std::uint8_t* data = nullptr;
    int width = 0;
    int height = 0;
    int stride = 0; ///< bytes from one row to the next (at least 4 * width)
};

} // namespace sph
