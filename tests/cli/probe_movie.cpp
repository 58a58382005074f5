// sph_probe_movie FILE: opens an MP4 with libavformat, decodes every video frame with libavcodec
// and prints "frames N WxH". Exit 1 when the file does not open, has no video stream or a frame
// does not decode: the resume and signal tests use it to check that a movie plays.
extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
}
#include <cstdio>

int main(int argc, char** argv) {
    if (argc != 2) {
        std::fprintf(stderr, "usage: sph_probe_movie FILE\n");
        return 2;
    }
    AVFormatContext* fmt = nullptr;
    if (avformat_open_input(&fmt, argv[1], nullptr, nullptr) < 0 ||
        avformat_find_stream_info(fmt, nullptr) < 0) {
        std::fprintf(stderr, "%s: not a readable movie\n", argv[1]);
        return 1;
    }
    const int vs = av_find_best_stream(fmt, AVMEDIA_TYPE_VIDEO, -1, -1, nullptr, 0);
    if (vs < 0) {
        std::fprintf(stderr, "%s: no video stream\n", argv[1]);
        return 1;
    }
    const AVCodecParameters* par = fmt->streams[vs]->codecpar;
    const AVCodec* codec = avcodec_find_decoder(par->codec_id);
    AVCodecContext* dec = avcodec_alloc_context3(codec);
    avcodec_parameters_to_context(dec, par);
    if (!codec || avcodec_open2(dec, codec, nullptr) < 0) {
        std::fprintf(stderr, "%s: no decoder for its video\n", argv[1]);
        return 1;
    }
    AVPacket* pkt = av_packet_alloc();
    AVFrame* frame = av_frame_alloc();
    long frames = 0;
    auto drain = [&] {
        while (avcodec_receive_frame(dec, frame) == 0)
            ++frames;
    };
    while (av_read_frame(fmt, pkt) >= 0) {
        if (pkt->stream_index == vs) {
            if (avcodec_send_packet(dec, pkt) < 0) {
                std::fprintf(stderr, "%s: a packet does not decode\n", argv[1]);
                return 1;
            }
            drain();
        }
        av_packet_unref(pkt);
    }
    avcodec_send_packet(dec, nullptr);
    drain();
    std::printf("frames %ld %dx%d\n", frames, par->width, par->height);
    av_frame_free(&frame);
    av_packet_free(&pkt);
    avcodec_free_context(&dec);
    avformat_close_input(&fmt);
    return frames > 0 ? 0 : 1;
}
