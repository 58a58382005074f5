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

} // namespace sph
