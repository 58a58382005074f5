#pragma once
// Image resampling for smaller outputs (GIFs for web pages).
#include "sph/image.hpp"

namespace sph::media {

/// Area-averaging resample to width x height (each output pixel is the mean of the input area it
/// covers, weighted by overlap): no aliasing when shrinking. Deterministic integer rounding.
/// Throws sph::InputError for a non-positive size.
Image resizeArea(const Image& src, int width, int height);

struct Size {
    int width, height;
};

/// The size shrinkToWidth gives a w x h image: `width` wide, the height following the aspect
/// ratio (rounded up to even, at least 2); w x h itself when it is already no wider.
Size shrunkSize(int w, int h, int width);

/// resizeArea to shrunkSize(src.width, src.height, width).
Image shrinkToWidth(const Image& src, int width);

} // namespace sph::media
