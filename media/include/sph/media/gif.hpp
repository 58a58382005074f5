#pragma once
// Animated GIFs from sph::Image frames, through libavcodec's GIF encoder and libavformat's muxer.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "sph/image.hpp"

namespace sph::media {

/// Writes an endlessly looping animated GIF. Each frame gets its own 256-colour palette chosen
/// deterministically from the frame (colours binned on a 5-bit-per-channel grid, palette picked
/// by greedy farthest-point selection weighted by frequency, every pixel mapped to the nearest
/// palette entry, no dithering), so the same frames always give the same bytes. Flat-shaded
/// renderings with a colour map survive this well; photographs would band. Written to `path +
/// ".tmp"` and renamed by finish().
class GifWriter {
public:
    /// `delay_cs` = display time of each frame in hundredths of a second (>= 2; browsers clamp
    /// smaller delays to 10). Throws sph::InputError for bad sizes or delay, sph::IoError on open.
    GifWriter(const std::string& path, int width, int height, int delay_cs);
    ~GifWriter();
    GifWriter(const GifWriter&) = delete;
    GifWriter& operator=(const GifWriter&) = delete;

    /// Appends a width x height RGB or RGBA frame (alpha is ignored).
    void addFrame(const Image& frame);
    /// Flushes, writes the trailer and renames the temp file onto `path`. Idempotent.
    void finish();
    long long frameCount() const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

/// The palette quantiser GifWriter uses, exposed for tests: fills `indices` (width*height) and
/// `palette` (up to 256 packed 0xRRGGBB entries) from an RGB/RGBA image.
void quantizeImage(const Image& img, std::vector<std::uint8_t>& indices,
                   std::vector<std::uint32_t>& palette);

} // namespace sph::media
