#pragma once
// PNG files for sph::Image (8-bit RGB or RGBA).
#include <cstdint>
#include <string>

#include "sph/image.hpp"

namespace sph::media {

/// Writes `img` (channels 3 or 4) as an 8-bit PNG. The data goes to `path + ".tmp"` first and is
/// renamed onto `path` only once complete, so a failure never leaves a truncated file behind.
/// Throws sph::IoError (path and reason) on failure, sph::InputError for an unsupported image.
void writePng(const std::string& path, const Image& img);
/// The same with the physical resolution: a pHYs chunk of round(dpi / 0.0254) pixels per metre
/// in x and y (11811 at 300 dpi), so viewers and page layout programs print it at `dpi`.
/// `dpi` <= 0 writes no pHYs chunk.
void writePng(const std::string& path, const Image& img, double dpi);

/// The pHYs chunk of a PNG: pixels per metre in x and y and whether the unit is the metre
/// (unit = 1) rather than an aspect ratio only (unit = 0). `present` is false when the file has
/// none. Throws sph::IoError when the file is not a readable PNG.
struct PngResolution {
    bool present = false;
    std::uint32_t x_per_unit = 0, y_per_unit = 0;
    bool metre = false;
    double dpiX() const { return metre ? x_per_unit * 0.0254 : 0; }
};
PngResolution readPngResolution(const std::string& path);

/// The largest image readPng decodes: 100 million pixels (10000 x 10000). The count is checked
/// from the header before anything is allocated or decoded, so a small file claiming a huge image
/// costs nothing. At the limit `sphmovie diff` needs about 1.5 GB.
inline constexpr std::uint64_t kMaxPngPixels = 100'000'000;

/// Reads a PNG of any colour type, bit depth and interlacing as its stored values (no gamma or
/// colour-space conversion): palette and grey images are expanded to 8-bit RGB, 16-bit samples
/// are rounded to 8 bits (v16 * 255 / 65535), images with alpha (or a tRNS chunk) come back as
/// RGBA. Throws sph::InputError for an image over kMaxPngPixels, sph::IoError (path and reason)
/// for anything else that cannot be read: a missing or non-regular file, no PNG signature, a
/// damaged or truncated stream.
Image readPng(const std::string& path);

} // namespace sph::media
