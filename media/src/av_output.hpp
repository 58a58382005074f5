#pragma once
// What the MP4 and GIF writers share: an opened encoder feeding a muxer that writes a temporary
// file, the send-frame / receive-packet loop, the flush at the end, the trailer, and the rename
// onto the final path (an unfinished output removes its temporary file instead).
#include "av_api.hpp"

#include <cstdint>
#include <string>

namespace sph::media::detail {

/// FFmpeg's text for an error code.
std::string avErr(int code);

struct AvOutput {
    std::string kind; ///< "video" or "GIF", for messages
    std::string path, tmp;
    AVFormatContext* fmt = nullptr;
    AVCodecContext* enc = nullptr;
    AVStream* stream = nullptr;
    AVFrame* frame = nullptr;
    AVPacket* pkt = nullptr;
    long long frames = 0;
    bool finished = false;
    std::int64_t default_duration = 0; ///< > 0: packets without a duration get this one

    explicit AvOutput(std::string kind_) : kind(std::move(kind_)) {}
    AvOutput(const AvOutput&) = delete;
    AvOutput& operator=(const AvOutput&) = delete;
    ~AvOutput();

    /// Frees the encoder, frame, packet and muxer (closing the file).
    void release();
    /// Sends `f` (nullptr = flush) and writes every packet the encoder hands back.
    void encode(AVFrame* f);
    /// Flushes the encoder, writes the trailer, closes and renames tmp onto path. Idempotent.
    void finish();
};

} // namespace sph::media::detail
