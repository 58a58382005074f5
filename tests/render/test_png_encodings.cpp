// One picture written in every PNG encoding (libpng's full API: RGB, RGBA, grey, grey+alpha,
// palette with and without tRNS, 4/8/16 bits, interlaced) reads back as the same colours, so
// `sphmovie diff` scores every pair 0; alpha is composited over white; a file claiming more than
// kMaxPngPixels is refused from its header.
#include <gtest/gtest.h>

#include <png.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "sph/error.hpp"
#include "sph/media/compare.hpp"
#include "sph/media/png.hpp"

using sph::Image;
using namespace sph::media;
namespace fs = std::filesystem;

namespace {

fs::path scratch(const std::string& name) {
    const fs::path dir = fs::temp_directory_path() / "sph_png_encodings";
    fs::create_directories(dir);
    return dir / name;
}

/// How a test picture is stored: colour type, bit depth, interlacing, palette and tRNS.
struct Encoding {
    int color_type = PNG_COLOR_TYPE_RGB;
    int bit_depth = 8;
    bool interlaced = false;
    bool trns = false; ///< palette only: a tRNS chunk (all 255: opaque)
};

/// Writes `samples` (per pixel: grey or RGB, plus alpha when the colour type has it; 0..255
/// scaled to the bit depth: v * 257 for 16 bits, v / 17 for 4 bits) with libpng's full API.
void writeEncoded(const fs::path& path, int w, int h, const std::vector<int>& samples,
                  const Encoding& e) {
    std::FILE* f = std::fopen(path.c_str(), "wb");
    ASSERT_NE(f, nullptr);
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
    png_infop info = png_create_info_struct(png);
    if (setjmp(png_jmpbuf(png))) {
        png_destroy_write_struct(&png, &info);
        std::fclose(f);
        FAIL() << "libpng error writing " << path;
    }
    png_init_io(png, f);
    png_set_IHDR(png, info, w, h, e.bit_depth, e.color_type,
                 e.interlaced ? PNG_INTERLACE_ADAM7 : PNG_INTERLACE_NONE,
                 PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    const int per_pixel = e.color_type == PNG_COLOR_TYPE_PALETTE ? 3 : png_get_channels(png, info);
    std::vector<png_color> palette;
    std::map<std::vector<int>, int> index;
    std::vector<std::vector<png_byte>> rows(h);
    for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
            const int* s = &samples[(std::size_t(y) * w + x) * per_pixel];
            if (e.color_type == PNG_COLOR_TYPE_PALETTE) {
                const std::vector<int> rgb(s, s + 3);
                auto [it, added] = index.emplace(rgb, int(palette.size()));
                if (added)
                    palette.push_back({png_byte(s[0]), png_byte(s[1]), png_byte(s[2])});
                rows[y].push_back(png_byte(it->second));
                continue;
            }
            for (int c = 0; c < per_pixel; ++c) {
                if (e.bit_depth == 16) {
                    const int v = s[c] * 257;
                    rows[y].push_back(png_byte(v >> 8));
                    rows[y].push_back(png_byte(v & 0xff));
                } else {
                    rows[y].push_back(png_byte(e.bit_depth == 8 ? s[c] : s[c] / 17));
                }
            }
        }
    }
    if (e.color_type == PNG_COLOR_TYPE_PALETTE) {
        ASSERT_LE(palette.size(), 256u);
        png_set_PLTE(png, info, palette.data(), int(palette.size()));
        if (e.trns) {
            std::vector<png_byte> alpha(palette.size(), 255);
            png_set_tRNS(png, info, alpha.data(), int(alpha.size()), nullptr);
        }
    }
    png_write_info(png, info);
    if (e.bit_depth < 8)
        png_set_packing(png); // one sample per byte in, packed in the file
    std::vector<png_bytep> ptrs;
    for (auto& r : rows)
        ptrs.push_back(r.data());
    png_write_image(png, ptrs.data());
    png_write_end(png, nullptr);
    png_destroy_write_struct(&png, &info);
    std::fclose(f);
}

constexpr int kW = 37, kH = 23; // odd sizes exercise the interlace passes

using Pixel = std::array<int, 3>;

/// 16 grey levels (multiples of 17: exact at 4, 8 and 16 bits) with a dark square.
Pixel greyAt(int x, int y) {
    const int g = (x > 10 && x < 20 && y > 5 && y < 15) ? 0 : 17 * ((x + y) % 16);
    return {g, g, g};
}

/// A few colours (a palette fits) in bands, with a marked square.
Pixel colourAt(int x, int y) {
    if (x > 10 && x < 20 && y > 5 && y < 15)
        return {200, 30, 40};
    static const Pixel band[] = {
        {255, 255, 255}, {0, 0, 0}, {12, 120, 250}, {250, 200, 0}, {90, 180, 90}};
    return band[(x / 4 + y / 3) % 5];
}

/// The samples of a picture for a colour type: grey (the first component) or RGB, then alpha
/// 255 when the type has alpha.
std::vector<int> samplesOf(Pixel (*picture)(int, int), int color_type) {
    std::vector<int> s;
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x) {
            const Pixel p = picture(x, y);
            const bool rgb = color_type & PNG_COLOR_MASK_COLOR;
            s.insert(s.end(), p.begin(), p.begin() + (rgb ? 3 : 1));
            if (color_type & PNG_COLOR_MASK_ALPHA)
                s.push_back(255);
        }
    return s;
}

/// Writes each encoding of a picture, reads every file back and diffs every pair.
void expectAllPairsZero(const std::map<std::string, Encoding>& encodings,
                        Pixel (*picture)(int, int), const std::string& prefix) {
    std::map<std::string, Image> read;
    for (const auto& [name, e] : encodings) {
        const fs::path p = scratch(prefix + name + ".png");
        writeEncoded(p, kW, kH, samplesOf(picture, e.color_type), e);
        read[name] = onWhite(readPng(p.string()));
        EXPECT_EQ(read[name].channels, 3) << name;
        EXPECT_EQ(read[name].width, kW) << name;
    }
    for (const auto& [na, a] : read)
        for (const auto& [nb, b] : read) {
            const CompareResult r = compareImages(a, b);
            EXPECT_EQ(r.metric, 0.0) << na << " vs " << nb;
            EXPECT_EQ(r.max_channel_diff, 0) << na << " vs " << nb << ": not the same colours";
        }
}

} // namespace

TEST(PngEncodings, GreyPictureInEveryEncodingScoresZero) {
    const std::map<std::string, Encoding> enc = {
        {"grey4", {PNG_COLOR_TYPE_GRAY, 4}},
        {"grey8", {PNG_COLOR_TYPE_GRAY, 8}},
        {"grey16", {PNG_COLOR_TYPE_GRAY, 16}},
        {"grey8_interlaced", {PNG_COLOR_TYPE_GRAY, 8, true}},
        {"grey_alpha8", {PNG_COLOR_TYPE_GRAY_ALPHA, 8}},
        {"grey_alpha16", {PNG_COLOR_TYPE_GRAY_ALPHA, 16}},
        {"rgb8", {PNG_COLOR_TYPE_RGB, 8}},
        {"rgb16", {PNG_COLOR_TYPE_RGB, 16}},
        {"rgba8", {PNG_COLOR_TYPE_RGB_ALPHA, 8}},
        {"rgba16", {PNG_COLOR_TYPE_RGB_ALPHA, 16, true}},
        {"palette8", {PNG_COLOR_TYPE_PALETTE, 8}},
        {"palette4", {PNG_COLOR_TYPE_PALETTE, 4}},
    };
    expectAllPairsZero(enc, greyAt, "grey_");
}

TEST(PngEncodings, ColourPictureInEveryEncodingScoresZero) {
    const std::map<std::string, Encoding> enc = {
        {"rgb8", {PNG_COLOR_TYPE_RGB, 8}},
        {"rgb8_interlaced", {PNG_COLOR_TYPE_RGB, 8, true}},
        {"rgb16", {PNG_COLOR_TYPE_RGB, 16}},
        {"rgba8", {PNG_COLOR_TYPE_RGB_ALPHA, 8}},
        {"rgba16", {PNG_COLOR_TYPE_RGB_ALPHA, 16}},
        {"palette8", {PNG_COLOR_TYPE_PALETTE, 8}},
        {"palette8_trns", {PNG_COLOR_TYPE_PALETTE, 8, false, true}},
        {"palette4_interlaced", {PNG_COLOR_TYPE_PALETTE, 4, true}},
    };
    expectAllPairsZero(enc, colourAt, "colour_");
}

TEST(PngEncodings, SixteenBitsRoundToTheNearestEightBitValue) {
    // Not the simplified API's linear-light reading: 0x8080 is 128, 0x807f rounds to 128 too.
    const fs::path p = scratch("sixteen.png");
    std::vector<int> s(kW * kH * 3, 128);
    writeEncoded(p, kW, kH, s, {PNG_COLOR_TYPE_RGB, 16});
    const Image img = readPng(p.string());
    EXPECT_EQ(img.channels, 3);
    EXPECT_EQ(int(img.at(3, 4)[0]), 128);
}

TEST(PngEncodings, AlphaIsCompositedOverWhite) {
    // RGBA (200, 0, 100, a) against the RGB it shows on white; a fully transparent pixel is
    // white whatever its colour.
    Image rgba(4, 1, 4);
    const int alpha[4] = {255, 128, 1, 0};
    for (int x = 0; x < 4; ++x) {
        std::uint8_t* p = rgba.at(x, 0);
        p[0] = 200;
        p[1] = 0;
        p[2] = 100;
        p[3] = std::uint8_t(alpha[x]);
    }
    const fs::path p = scratch("alpha.png");
    writePng(p.string(), rgba);
    const Image w = onWhite(readPng(p.string()));
    ASSERT_EQ(w.channels, 3);
    EXPECT_EQ(int(w.at(0, 0)[0]), 200);
    EXPECT_EQ(int(w.at(0, 0)[1]), 0);
    EXPECT_EQ(int(w.at(1, 0)[0]), (200 * 128 + 255 * 127 + 127) / 255);
    EXPECT_EQ(int(w.at(1, 0)[1]), (255 * 127 + 127) / 255);
    for (int c = 0; c < 3; ++c)
        EXPECT_EQ(int(w.at(3, 0)[c]), 255);
    Image rgb(4, 1, 3);
    rgb.pixels = w.pixels;
    EXPECT_EQ(compareImages(onWhite(rgba), rgb).max_channel_diff, 0);
    // An RGB image passes through unchanged.
    EXPECT_EQ(onWhite(rgb), rgb);
}

TEST(PngEncodings, HugeHeaderRefusedBeforeDecoding) {
    // A valid IHDR claiming 30000 x 30000 with almost no data: refused from the header, no
    // allocation of 2.7 GB.
    const fs::path p = scratch("huge.png");
    std::FILE* f = std::fopen(p.c_str(), "wb");
    ASSERT_NE(f, nullptr);
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
    png_infop info = png_create_info_struct(png);
    if (setjmp(png_jmpbuf(png))) {
        FAIL() << "libpng error";
    }
    png_init_io(png, f);
    png_set_IHDR(png, info, 30000, 30000, 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
                 PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    png_write_info(png, info);
    // One tiny IDAT (zlib of a single zero byte) and IEND instead of 2.7 GB of rows.
    static const png_byte idat[] = {0x78, 0x9c, 0x63, 0x00, 0x00, 0x00, 0x01, 0x00, 0x01};
    png_write_chunk(png, reinterpret_cast<png_const_bytep>("IDAT"), idat, sizeof idat);
    png_write_chunk(png, reinterpret_cast<png_const_bytep>("IEND"), nullptr, 0);
    png_destroy_write_struct(&png, &info);
    std::fclose(f);
    EXPECT_LT(fs::file_size(p), 200u);
    try {
        readPng(p.string());
        FAIL() << "expected sph::InputError";
    } catch (const sph::InputError& e) {
        EXPECT_NE(std::string(e.what()).find("30000 x 30000"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("limit"), std::string::npos) << e.what();
    }
}

TEST(PngEncodings, TruncatedAndDamagedFilesAreIoErrors) {
    const fs::path good = scratch("good.png");
    writePng(good.string(), Image(40, 30, 3, 90));
    std::ifstream in(good, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const fs::path cut = scratch("cut.png");
    std::ofstream(cut, std::ios::binary) << bytes.substr(0, bytes.size() / 2);
    EXPECT_THROW(readPng(cut.string()), sph::IoError);
    std::string bad = bytes;
    bad[bad.size() / 2] ^= 0x55; // inside IDAT: a CRC or inflate error
    const fs::path damaged = scratch("damaged.png");
    std::ofstream(damaged, std::ios::binary) << bad;
    EXPECT_THROW(readPng(damaged.string()), sph::IoError);
    EXPECT_THROW(readPng(scratch("").string()), sph::IoError); // a directory
}
