#pragma once
// Perceptual-ish image comparison for rendering regression tests.
//
// The metric is built so that what changes between Mesa/llvmpipe versions, compilers or CPUs --
// anti-aliasing noise on disc edges, glyph hinting differences, an edge shifted by up to one
// pixel -- scores (nearly) zero, while a particle that moved, a changed colour or a missing
// overlay scores clearly above zero.
//
// Definition. For a pixel p of image A, let N_B(p) be the (2r+1)x(2r+1) neighbourhood of p in
// B (r = CompareOptions::radius, default 1, clipped at the border). p is "unexplained" when, for
// some channel c, A_c(p) lies outside [min_{q in N_B(p)} B_c(q) - T, max_{q in N_B(p)} B_c(q) + T]
// with T = CompareOptions::channel_threshold (default 16 of 255). The same test is run from B to
// A, and a pixel position counts as differing when it is unexplained in either direction.
// Because an anti-aliased or sub-pixel-shifted edge pixel is a blend of its neighbours, its value
// lies inside the neighbourhood's range and is explained. Patterns finer than the neighbourhood
// (the gaps of a particle lattice a few pixels across) resample non-linearly under sub-pixel
// shifts, so a pixel unexplained by the range test is still forgiven when the per-channel means
// over the (2m+1)x(2m+1) window around it (m = CompareOptions::mean_radius, default 2) agree
// within T in A and B: a shift preserves local mean brightness, a real change does not.
//
//   metric = differing_pixels / (width * height)    in [0, 1]
//   metric = 1 when sizes or channel counts differ (differing_pixels = -1 then).
//
// Reading the value:
//   metric == 0               identical up to AA noise and <= 1 px edge shifts;
//   metric <= kInvisible      (1e-4: ~92 scattered pixels of a 1280x720 frame) invisible;
//                             treat as "same image";
//   metric >  kInvisible      a visible change: e.g. one 20 px disc moved by its own diameter in
//                             a 200x200 image gives ~0.016; a missing colour bar gives > 0.01.
// Also check differing_pixels when a test image is small: one moved 3 px particle in a
// 1920x1080 frame is ~14 pixels (metric 7e-6), visible to a careful eye but below kInvisible.
#include <string>

#include "sph/image.hpp"

namespace sph::media {

struct CompareOptions {
    int channel_threshold = 16; ///< per-channel tolerance T (0..255) beyond the neighbourhood range
    int radius = 1;             ///< neighbourhood radius r in pixels (1 = 3x3)
    int mean_radius = 2; ///< box-mean window radius m for the second test (0 = no second test)
};

struct CompareResult {
    double metric = 0;        ///< fraction of differing pixels, 0..1 (see above)
    int differing_pixels = 0; ///< count of differing pixel positions; -1 for a size mismatch
    int max_channel_diff = 0; ///< largest plain |A-B| over all pixels and channels (no tolerance)
    double mean_abs_diff = 0; ///< plain mean |A-B| over all pixels and channels, 0..255
    /// Bounding box of the differing pixels (empty when none): x0 <= x < x1, y0 <= y < y1.
    int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
    bool same_size = true; ///< false when width, height or channels differ
};

/// Suggested upper bound of `metric` for two renderings to count as the same picture.
inline constexpr double kInvisible = 1e-4;

CompareResult compareImages(const Image& a, const Image& b, const CompareOptions& opt = {});

/// The picture as it shows on a white page: an RGBA image composited over white (each channel
/// (c a + 255 (255 - a)) / 255, rounded) as RGB; any other image unchanged. An image whose alpha
/// is 255 everywhere comes back as its RGB channels, so RGB and opaque RGBA encodings of one
/// picture compare equal; fully transparent pixels all read as white, whatever their colour.
Image onWhite(const Image& img);

/// Convenience: compareImages(a, b, opt).metric <= kInvisible.
bool looksSame(const Image& a, const Image& b, const CompareOptions& opt = {});

/// Diagnostic picture: A as a faded greyscale with differing pixels (per compareImages) in
/// pure red. Always RGB, A's size. When sizes differ the result is A's size, solid red.
Image diffImage(const Image& a, const Image& b, const CompareOptions& opt = {});

} // namespace sph::media
