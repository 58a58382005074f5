// PNG writing through libpng's simplified API (png_image_*, with a pHYs chunk spliced in for the
// print resolution); reading through the full API with
// explicit transforms, so that every colour type and bit depth comes back as its stored values in
// 8-bit RGB(A) (the simplified API treats 16-bit files as linear light and re-encodes them).
#include "sph/media/png.hpp"

#include <png.h>

#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <new>
#include <string>
#include <system_error>
#include <vector>

#include "sph/error.hpp"

namespace sph::media {

namespace {

std::uint32_t crc32(const unsigned char* data, std::size_t n, std::uint32_t crc = 0xFFFFFFFFu) {
    for (std::size_t i = 0; i < n; ++i) {
        crc ^= data[i];
        for (int k = 0; k < 8; ++k) {
            crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
        }
    }
    return crc;
}

void putBe32(std::vector<unsigned char>& out, std::uint32_t v) {
    for (int shift = 24; shift >= 0; shift -= 8) {
        out.push_back(static_cast<unsigned char>(v >> shift));
    }
}

/// A pHYs chunk (length, type, 9 data bytes, CRC over type and data).
std::vector<unsigned char> physChunk(std::uint32_t ppm) {
    std::vector<unsigned char> c;
    putBe32(c, 9);
    for (char ch : {'p', 'H', 'Y', 's'}) {
        c.push_back(static_cast<unsigned char>(ch));
    }
    putBe32(c, ppm);
    putBe32(c, ppm);
    c.push_back(1); // unit: metre
    putBe32(c, crc32(c.data() + 4, c.size() - 4) ^ 0xFFFFFFFFu);
    return c;
}

} // namespace

void writePng(const std::string& path, const Image& img) {
    writePng(path, img, 0);
}

void writePng(const std::string& path, const Image& img, double dpi) {
    if (img.channels != 3 && img.channels != 4) {
        throw InputError("writePng(" + path + "): image has " + std::to_string(img.channels) +
                         " channels; only 3 (RGB) and 4 (RGBA) are supported");
    }
    if (img.width <= 0 || img.height <= 0 ||
        img.pixels.size() != static_cast<std::size_t>(img.width) * img.height * img.channels) {
        throw InputError("writePng(" + path +
                         "): image is empty or its pixel buffer size does "
                         "not match width*height*channels");
    }
    const std::string tmp = path + ".tmp";
    png_image png;
    std::memset(&png, 0, sizeof png);
    png.version = PNG_IMAGE_VERSION;
    png.width = static_cast<png_uint_32>(img.width);
    png.height = static_cast<png_uint_32>(img.height);
    png.format = img.channels == 4 ? PNG_FORMAT_RGBA : PNG_FORMAT_RGB;
    // Frames are written by the hundred: favour speed (filter heuristics off, faster deflate).
    png.flags |= PNG_IMAGE_FLAG_FAST;
    const png_int_32 stride = static_cast<png_int_32>(img.width) * img.channels;

    // Into memory first (the simplified API writes no pHYs; the chunk is spliced in after
    // IHDR, which the PNG format puts first: 8 signature bytes + 25 bytes of IHDR). One pass
    // into a buffer of the largest size the image can take (PNG_IMAGE_PNG_SIZE_MAX: the
    // uncompressed rows and every chunk's overhead): asked for the size first, libpng would
    // compress the whole image once only to count its bytes.
    // (Where the bound overflows, 32-bit, the write fails short and reports the size it needs.)
    png_alloc_size_t size = PNG_IMAGE_PNG_SIZE_MAX(png);
    std::vector<unsigned char> data(size);
    int ok =
        png_image_write_to_memory(&png, data.data(), &size, 0, img.pixels.data(), stride, nullptr);
    if (!ok && size > data.size()) {
        data.resize(size);
        ok = png_image_write_to_memory(&png, data.data(), &size, 0, img.pixels.data(), stride,
                                       nullptr);
    }
    data.resize(ok ? size : 0);
    const std::string reason = ok ? std::string() : std::string(png.message);
    png_image_free(&png);
    if (!ok) {
        throw IoError("cannot write PNG " + path + ": libpng: " + reason);
    }
    constexpr std::size_t kAfterIhdr = 8 + 25;
    if (dpi > 0 && data.size() > kAfterIhdr) {
        const auto ppm = static_cast<std::uint32_t>(std::lround(dpi / 0.0254));
        const auto chunk = physChunk(ppm);
        data.insert(data.begin() + kAfterIhdr, chunk.begin(), chunk.end());
    }

    FILE* f = std::fopen(tmp.c_str(), "wb");
    if (!f) {
        throw IoError("cannot write PNG " + path + ": cannot open " + tmp + " (" +
                      std::strerror(errno) + "); check that the directory exists and is writable");
    }
    const bool write_failed = std::fwrite(data.data(), 1, data.size(), f) != data.size() ||
                              std::fflush(f) != 0 || std::ferror(f) != 0;
    const bool close_failed = std::fclose(f) != 0;
    if (write_failed || close_failed) {
        std::error_code ec;
        std::filesystem::remove(tmp, ec);
        throw IoError("cannot write PNG " + path + ": write error (disk full?)");
    }
    std::error_code ec;
    std::filesystem::rename(tmp, path, ec);
    if (ec) {
        std::filesystem::remove(tmp, ec);
        throw IoError("cannot write PNG " + path + ": rename from " + tmp +
                      " failed: " + ec.message());
    }
}

namespace {

// libpng reports errors by longjmp. The two functions that call into the decoder keep only
// trivially destructible locals, so a longjmp back to their setjmp skips no destructor; the
// image and the row pointers live in the caller.
struct PngReader {
    std::FILE* file = nullptr;
    png_structp png = nullptr;
    png_infop info = nullptr;
    char message[256] = {};
    png_uint_32 width = 0, height = 0;
    int channels = 0;
};

void onPngError(png_structp png, png_const_charp msg) {
    auto* r = static_cast<PngReader*>(png_get_error_ptr(png));
    std::snprintf(r->message, sizeof r->message, "%s", msg);
    png_longjmp(png, 1);
}

void onPngWarning(png_structp, png_const_charp) {}

/// Reads the header and sets up the transforms to 8-bit RGB or RGBA. False on a decoder error.
bool readPngHeader(PngReader& r) {
    if (setjmp(png_jmpbuf(r.png)))
        return false;
    png_init_io(r.png, r.file);
    png_read_info(r.png, r.info);
    r.width = png_get_image_width(r.png, r.info);
    r.height = png_get_image_height(r.png, r.info);
    if (std::uint64_t(r.width) * r.height > kMaxPngPixels)
        return true; // refused by the caller before anything is decoded
    // Stored values as they are (no gamma or colour-space conversion): palette -> RGB, grey of
    // 1..4 bits -> 8, tRNS -> alpha, 16 bits -> 8 (rounded), grey -> RGB.
    png_set_expand(r.png);
#ifdef PNG_READ_SCALE_16_TO_8_SUPPORTED
    png_set_scale_16(r.png);
#else
    png_set_strip_16(r.png);
#endif
    png_set_gray_to_rgb(r.png);
    png_set_interlace_handling(r.png);
    png_read_update_info(r.png, r.info);
    r.channels = png_get_channels(r.png, r.info);
    return true;
}

bool readPngRows(PngReader& r, png_bytepp rows) {
    if (setjmp(png_jmpbuf(r.png)))
        return false;
    png_read_image(r.png, rows);
    return true;
}

} // namespace

Image readPng(const std::string& path) {
    std::error_code ec;
    if (std::filesystem::exists(path, ec) && !std::filesystem::is_regular_file(path, ec))
        throw IoError("cannot read PNG " + path + ": not a regular file");
    PngReader r;
    r.file = std::fopen(path.c_str(), "rb");
    if (!r.file)
        throw IoError("cannot read PNG " + path + ": " + std::strerror(errno));
    struct Close {
        PngReader& r;
        ~Close() {
            png_destroy_read_struct(&r.png, &r.info, nullptr);
            std::fclose(r.file);
        }
    } close{r};
    unsigned char sig[8] = {};
    if (std::fread(sig, 1, sizeof sig, r.file) != sizeof sig || png_sig_cmp(sig, 0, sizeof sig))
        throw IoError("cannot read PNG " + path + ": not a PNG file (no PNG signature)");
    r.png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &r, onPngError, onPngWarning);
    if (r.png)
        r.info = png_create_info_struct(r.png);
    if (!r.png || !r.info)
        throw std::bad_alloc();
    png_set_sig_bytes(r.png, sizeof sig);
    if (!readPngHeader(r))
        throw IoError("cannot read PNG " + path + ": " + r.message);
    if (std::uint64_t(r.width) * r.height > kMaxPngPixels)
        throw InputError("PNG " + path + " claims " + std::to_string(r.width) + " x " +
                         std::to_string(r.height) + " pixels, more than the limit of " +
                         std::to_string(kMaxPngPixels) + " pixels; refused before decoding");
    if (r.channels != 3 && r.channels != 4)
        throw IoError("cannot read PNG " + path + ": " + std::to_string(r.channels) +
                      " channels after expansion");
    Image img(static_cast<int>(r.width), static_cast<int>(r.height), r.channels);
    std::vector<png_bytep> rows(r.height);
    for (png_uint_32 y = 0; y < r.height; ++y)
        rows[y] = img.at(0, static_cast<int>(y));
    if (!readPngRows(r, rows.data()))
        throw IoError("cannot read PNG " + path + ": " + r.message);
    return img;
}

PngResolution readPngResolution(const std::string& path) {
    // Walks the chunks up to the image data (pHYs must come before IDAT).
    std::FILE* f = std::fopen(path.c_str(), "rb");
    if (!f)
        throw IoError("cannot read PNG " + path + ": " + std::strerror(errno));
    struct Close {
        std::FILE* f;
        ~Close() { std::fclose(f); }
    } close{f};
    unsigned char sig[8] = {};
    if (std::fread(sig, 1, 8, f) != 8 || png_sig_cmp(sig, 0, 8))
        throw IoError("cannot read PNG " + path + ": not a PNG file (no PNG signature)");
    auto be32 = [](const unsigned char* p) {
        return (std::uint32_t(p[0]) << 24) | (std::uint32_t(p[1]) << 16) |
               (std::uint32_t(p[2]) << 8) | p[3];
    };
    PngResolution r;
    for (;;) {
        unsigned char head[8];
        if (std::fread(head, 1, 8, f) != 8)
            throw IoError("cannot read PNG " + path + ": truncated before the image data");
        const std::uint32_t len = be32(head);
        const std::string type(reinterpret_cast<const char*>(head + 4), 4);
        if (type == "IDAT" || type == "IEND")
            return r;
        if (type == "pHYs" && len == 9) {
            unsigned char d[9];
            if (std::fread(d, 1, 9, f) != 9)
                throw IoError("cannot read PNG " + path + ": truncated pHYs chunk");
            r.present = true;
            r.x_per_unit = be32(d);
            r.y_per_unit = be32(d + 4);
            r.metre = d[8] == 1;
            return r;
        }
        if (std::fseek(f, static_cast<long>(len) + 4, SEEK_CUR) != 0)
            throw IoError("cannot read PNG " + path + ": truncated chunk " + type);
    }
}

} // namespace sph::media
