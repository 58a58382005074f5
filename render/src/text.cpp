// FreeType glyph rasterisation and alpha blending onto sph::Image.
#include "sph/render/text.hpp"

#include <fontconfig/fontconfig.h>
#include <ft2build.h>
#include FT_FREETYPE_H

#include <algorithm>
#include <filesystem>

#include "sph/error.hpp"

namespace sph::render {

namespace {

std::string findDejaVu() {
    FcConfig* config = FcInitLoadConfigAndFonts();
    if (!config) {
        throw Error("fontconfig could not load its configuration; install fontconfig and "
                    "fonts-dejavu-core");
    }
    FcPattern* pat = FcNameParse(reinterpret_cast<const FcChar8*>("DejaVu Sans"));
    FcConfigSubstitute(config, pat, FcMatchPattern);
    FcDefaultSubstitute(pat);
    FcResult result = FcResultNoMatch;
    FcPattern* match = FcFontMatch(config, pat, &result);
    std::string path;
    if (match) {
        FcChar8* file = nullptr;
        if (FcPatternGetString(match, FC_FILE, 0, &file) == FcResultMatch && file) {
            path = reinterpret_cast<const char*>(file);
        }
        FcPatternDestroy(match);
    }
    FcPatternDestroy(pat);
    FcConfigDestroy(config);
    if (path.empty() || !std::filesystem::exists(path)) {
        throw Error("no font found for text labels: fontconfig matched no file for \"DejaVu "
                    "Sans\"; install the Debian package fonts-dejavu-core (apt-get install "
                    "fonts-dejavu-core)");
    }
    return path;
}

// Decodes UTF-8; invalid bytes become U+FFFD.
std::u32string decodeUtf8(std::string_view s) {
    std::u32string out;
    for (std::size_t i = 0; i < s.size();) {
        const auto c = static_cast<unsigned char>(s[i]);
        int len = c < 0x80 ? 1 : (c >> 5) == 6 ? 2 : (c >> 4) == 14 ? 3 : (c >> 3) == 30 ? 4 : 0;
        if (len == 0 || i + len > s.size()) {
            out.push_back(0xFFFD);
            ++i;
            continue;
        }
        char32_t cp = len == 1 ? c : c & (0x7F >> len);
        for (int k = 1; k < len; ++k) {
            cp = (cp << 6) | (static_cast<unsigned char>(s[i + k]) & 0x3F);
        }
        out.push_back(cp);
        i += len;
    }
    return out;
}

} // namespace

struct TextRenderer::Impl {
    FT_Library lib = nullptr;
    FT_Face face = nullptr;
    std::string path;
    int current_px = 0;
    std::map<std::pair<int, char32_t>, Glyph> cache;
};

TextRenderer::TextRenderer(const std::string& font_file) : impl_(std::make_unique<Impl>()) {
    impl_->path = font_file.empty() ? findDejaVu() : font_file;
    if (FT_Init_FreeType(&impl_->lib) != 0) {
        throw Error("FreeType failed to initialise");
    }
    if (FT_New_Face(impl_->lib, impl_->path.c_str(), 0, &impl_->face) != 0) {
        FT_Done_FreeType(impl_->lib);
        impl_->lib = nullptr;
        throw Error("FreeType cannot open the font " + impl_->path +
                    "; reinstall fonts-dejavu-core or pass another TrueType file");
    }
}

TextRenderer::~TextRenderer() {
    if (impl_->face) {
        FT_Done_Face(impl_->face);
    }
    if (impl_->lib) {
        FT_Done_FreeType(impl_->lib);
    }
}

const std::string& TextRenderer::fontPath() const {
    return impl_->path;
}

const TextRenderer::Glyph& TextRenderer::glyph(char32_t cp, int px) {
    const auto key = std::make_pair(px, cp);
    auto it = impl_->cache.find(key);
    if (it != impl_->cache.end()) {
        return it->second;
    }
    if (impl_->current_px != px) {
        FT_Set_Pixel_Sizes(impl_->face, 0, static_cast<FT_UInt>(px));
        impl_->current_px = px;
    }
    Glyph g;
    if (FT_Load_Char(impl_->face, cp, FT_LOAD_RENDER) == 0) {
        const FT_GlyphSlot slot = impl_->face->glyph;
        const FT_Bitmap& bm = slot->bitmap;
        g.left = slot->bitmap_left;
        g.top = slot->bitmap_top;
        g.w = static_cast<int>(bm.width);
        g.h = static_cast<int>(bm.rows);
        g.advance = static_cast<int>((slot->advance.x + 32) >> 6);
        g.alpha.resize(static_cast<std::size_t>(g.w) * g.h);
        for (int r = 0; r < g.h; ++r) {
            for (int c = 0; c < g.w; ++c) {
                g.alpha[static_cast<std::size_t>(r) * g.w + c] = bm.buffer[r * bm.pitch + c];
            }
        }
    }
    return impl_->cache.emplace(key, std::move(g)).first->second;
}

int TextRenderer::width(std::string_view text, int px) {
    int w = 0;
    for (char32_t cp : decodeUtf8(text)) {
        w += glyph(cp, px).advance;
    }
    return w;
}

int TextRenderer::ascent(int px) {
    FT_Set_Pixel_Sizes(impl_->face, 0, static_cast<FT_UInt>(px));
    impl_->current_px = px;
    return static_cast<int>((impl_->face->size->metrics.ascender + 63) >> 6);
}

int TextRenderer::descent(int px) {
    FT_Set_Pixel_Sizes(impl_->face, 0, static_cast<FT_UInt>(px));
    impl_->current_px = px;
    return static_cast<int>((-impl_->face->size->metrics.descender + 63) >> 6);
}

void TextRenderer::draw(Image& img, std::string_view text, int x, int y, int px, const Rgb& color,
                        HAlign h, VAlign v, bool rotated) {
    const int asc = ascent(px), desc = descent(px);
    const int w = width(text, px);
    // Lay the text out in an unrotated box [0, w) x [0, asc + desc), baseline at asc.
    int ox = h == HAlign::Left ? 0 : h == HAlign::Center ? -w / 2 : -w;
    int oy = v == VAlign::Top        ? 0
             : v == VAlign::Middle   ? -(asc + desc) / 2
             : v == VAlign::Baseline ? -asc
                                     : -(asc + desc);
    int pen = 0;
    for (char32_t cp : decodeUtf8(text)) {
        const Glyph& g = glyph(cp, px);
        for (int r = 0; r < g.h; ++r) {
            for (int c = 0; c < g.w; ++c) {
                const int a = g.alpha[static_cast<std::size_t>(r) * g.w + c];
                if (a == 0) {
                    continue;
                }
                const int bx = ox + pen + g.left + c; // box coords relative to the anchor
                const int by = oy + asc - g.top + r;
                if (!rotated) {
                    blendPixel(img, x + bx, y + by, color, a);
                } else {
                    // 90 degrees counter-clockwise: box x runs up the image, box y runs right.
                    blendPixel(img, x + by, y - bx, color, a);
                }
            }
        }
        pen += g.advance;
    }
}

void blendPixel(Image& img, int x, int y, const Rgb& color, int a) {
    if (x < 0 || y < 0 || x >= img.width || y >= img.height || a <= 0) {
        return;
    }
    std::uint8_t* p = img.at(x, y);
    for (int c = 0; c < 3; ++c) {
        p[c] = static_cast<std::uint8_t>((p[c] * (255 - a) + color[c] * a + 127) / 255);
    }
}

void fillRect(Image& img, int x0, int y0, int x1, int y1, const Rgb& color) {
    x0 = std::max(x0, 0);
    y0 = std::max(y0, 0);
    x1 = std::min(x1, img.width);
    y1 = std::min(y1, img.height);
    for (int y = y0; y < y1; ++y) {
        for (int x = x0; x < x1; ++x) {
            std::uint8_t* p = img.at(x, y);
            p[0] = color[0];
            p[1] = color[1];
            p[2] = color[2];
        }
    }
}

void strokeRect(Image& img, int x0, int y0, int x1, int y1, const Rgb& color, int t) {
    fillRect(img, x0 - t, y0 - t, x1 + t, y0, color);
    fillRect(img, x0 - t, y1, x1 + t, y1 + t, color);
    fillRect(img, x0 - t, y0, x0, y1, color);
    fillRect(img, x1, y0, x1 + t, y1, color);
}

} // namespace sph::render
