// PNG writing through libpng's simplified API (png_image_*); reading through the full API with
// explicit transforms, so that every colour type and bit depth comes back as its stored values in
// 8-bit RGB(A) (the simplified API treats 16-bit files as linear light and re-encodes them).
#include "sph/media/png.hpp"

#include <png.h>

#include <cerrno>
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

void writePng(const std::string& path, const Image& img) {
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

    FILE* f = std::fopen(tmp.c_str(), "wb");
    if (!f) {
        throw IoError("cannot write PNG " + path + ": cannot open " + tmp + " (" +
                      std::strerror(errno) + "); check that the directory exists and is writable");
    }
    const int ok = png_image_write_to_stdio(
        &png, f, 0, img.pixels.data(), static_cast<png_int_32>(img.width) * img.channels, nullptr);
    const std::string reason = ok ? std::string() : std::string(png.message);
    png_image_free(&png);
    const bool write_failed = std::fflush(f) != 0 || std::ferror(f) != 0;
    const bool close_failed = std::fclose(f) != 0;
    if (!ok || write_failed || close_failed) {
        std::error_code ec;
        std::filesystem::remove(tmp, ec);
        throw IoError("cannot write PNG " + path + ": " +
                      (!ok ? "libpng: " + reason : std::string("write error (disk full?)")));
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

} // namespace sph::media
