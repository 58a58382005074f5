#pragma once
// MP4 movies from a sequence of sph::Image frames, through libyuv and libavcodec/libavformat.
#include <memory>
#include <string>

#include "sph/image.hpp"

namespace sph::media {

/// Encodes frames into an MP4 (or any container libavformat infers from the extension).
///
/// Codec: H.264 in yuv420p (libx264 when available, else the first other H.264 encoder that
/// opens); when no H.264 encoder opens, MPEG-4 part 2 is used instead and codecName() says so.
/// Frames get pts = frame index in a 1/fps time base. The file is written to `path + ".tmp"` and
/// renamed onto `path` by finish(); an unfinished writer (exception, early return) deletes its
/// temp file in the destructor, so `path` is either a complete movie or untouched.
///
/// Errors: sph::InputError for odd or non-positive sizes, bad fps/crf, or a frame of the wrong
/// size; sph::IoError for failures to open, encode or write.
class VideoWriter {
public:
    /// `width` and `height` must be even (yuv420p halves the chroma planes). `crf` is the H.264
    /// constant rate factor (0..51, lower = better; 18-23 is visually clean for renderings);
    /// `preset` x264's speed preset (ultrafast ... slow: faster encoding, larger files at the
    /// same quality), ignored by the MPEG-4 fallback.
    VideoWriter(const std::string& path, int width, int height, int fps, int crf = 20,
                const std::string& preset = "veryfast");
    ~VideoWriter();
    VideoWriter(const VideoWriter&) = delete;
    VideoWriter& operator=(const VideoWriter&) = delete;

    /// Appends one frame; it must be width x height with 3 or 4 channels (alpha is ignored).
    void addFrame(const Image& frame);
    /// The same for a frame in cairo's RGB24 layout (the renderer's own, Renderer::drawFrame):
    /// converted to YUV from there, the same bytes as the frame's RGB Image would give.
    void addFrame(const XrgbFrame& frame);
    /// Flushes the encoder, writes the trailer and renames the temp file onto the final path.
    /// Calling it twice is harmless.
    void finish();

    /// Name of the libavcodec encoder in use, e.g. "libx264" or (fallback) "mpeg4".
    const std::string& codecName() const;
    /// True when no H.264 encoder could be opened and MPEG-4 part 2 is used instead.
    bool isFallback() const;
    /// Frames added so far.
    long long frameCount() const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

/// Loads FFmpeg's libraries now; the first VideoWriter or GifWriter otherwise does (they are not
/// linked, so that a process that writes no movie does not load them: 30 ms of every start).
/// Calling it again, or from several threads, is harmless. Throws sph::IoError when they cannot
/// be loaded.
void loadCodecs();

} // namespace sph::media
