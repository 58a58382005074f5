#pragma once
// PNG files for sph::Image (8-bit RGB or RGBA).
#include <string>

#include "sph/image.hpp"

namespace sph::media {

/// Writes `img` (channels 3 or 4) as an 8-bit PNG. The data goes to `path + ".tmp"` first and is
/// renamed onto `path` only once complete, so a failure never leaves a truncated file behind.
/// Throws sph::IoError (path and reason) on failure, sph::InputError for an unsupported image.
void writePng(const std::string& path, const Image& img);

/// Reads a PNG of any colour type and bit depth. Palette, grey and 16-bit images are expanded to
/// 8-bit RGB; images with alpha (or a tRNS chunk) come back as RGBA. Throws sph::IoError.
Image readPng(const std::string& path);

} // namespace sph::media
