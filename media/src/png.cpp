// PNG reading and writing through libpng's simplified API (png_image_*), which handles every
// colour type and bit depth and reports errors as strings instead of longjmp.
#include "sph/media/png.hpp"

#include <png.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <system_error>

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

Image readPng(const std::string& path) {
    png_image png;
    std::memset(&png, 0, sizeof png);
    png.version = PNG_IMAGE_VERSION;
    if (!png_image_begin_read_from_file(&png, path.c_str())) {
        const std::string reason = png.message;
        png_image_free(&png);
        throw IoError("cannot read PNG " + path + ": " + reason);
    }
    const bool alpha = (png.format & PNG_FORMAT_FLAG_ALPHA) != 0;
    png.format = alpha ? PNG_FORMAT_RGBA : PNG_FORMAT_RGB;
    Image img(static_cast<int>(png.width), static_cast<int>(png.height), alpha ? 4 : 3);
    if (!png_image_finish_read(&png, nullptr, img.pixels.data(),
                               static_cast<png_int_32>(img.width) * img.channels, nullptr)) {
        const std::string reason = png.message;
        png_image_free(&png);
        throw IoError("cannot read PNG " + path + ": " + reason);
    }
    png_image_free(&png);
    return img;
}

} // namespace sph::media
