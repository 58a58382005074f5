#pragma once
#include <string>

#include "sph/image.hpp"

namespace sph::app {

struct DiffOptions {
    std::string a, b;      ///< PNG files to compare
    double threshold = -1; ///< < 0: the documented default (media::kInvisible)
    std::string out;       ///< diff image path; empty = none
    bool quiet = false;
};

/// `sphmovie diff`: compares A and B with media::compareImages on their colours as they show on
/// white (media::onWhite: any PNG encoding, alpha composited over white), prints the metric, the
/// number of differing pixels and their bounding box, and writes media::diffImage to `out` when
/// given. Returns 0 when metric <= threshold, 1 beyond. Bad input -- a missing file, a file that
/// is not a regular file or not a PNG, an image over media::kMaxPngPixels, images of different
/// sizes, a threshold outside [0, 1] -- throws sph::InputError naming the file and the problem
/// (main maps it to exit 2).
int diffCommand(const DiffOptions& opt);

/// Reads a PNG for comparison (as media::readPng: RGB or RGBA). Throws sph::InputError for a
/// missing file ("no such file"), one that is not a regular file (never opened: a FIFO would
/// block), a file that is not a PNG ("not a PNG file"), an image over the pixel limit or an
/// unreadable one (the decoder's reason).
Image readPngForDiff(const std::string& path);

/// Help text describing the metric's scale (shown by `sphmovie diff --help`).
std::string diffHelp();

} // namespace sph::app
