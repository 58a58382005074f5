#pragma once
// Text on sph::Image through FreeType, with DejaVu Sans located by fontconfig.
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "sph/image.hpp"
#include "sph/render/colormap.hpp"

namespace sph::render {

enum class HAlign { Left, Center, Right };
enum class VAlign { Top, Middle, Baseline, Bottom };

/// Anti-aliased text renderer. The font is DejaVu Sans as matched by fontconfig
/// (FcFontMatch "DejaVu Sans"); throws sph::Error naming the Debian package (fonts-dejavu-core)
/// when fontconfig finds no usable font file. Glyph bitmaps are cached per pixel size.
/// UTF-8 input; DejaVu covers Greek and superscripts (rho, m^3 as "ρ", "m³").
class TextRenderer {
public:
    /// `font_file` empty = ask fontconfig for DejaVu Sans.
    explicit TextRenderer(const std::string& font_file = {});
    ~TextRenderer();
    TextRenderer(const TextRenderer&) = delete;
    TextRenderer& operator=(const TextRenderer&) = delete;

    /// Path of the font file in use.
    const std::string& fontPath() const;

    /// Advance width in pixels of `text` at `px` pixels per em.
    int width(std::string_view text, int px);
    /// Ascender and descender (positive, pixels) at `px`.
    int ascent(int px);
    int descent(int px);

    /// Draws `text` with its anchor at (x, y): horizontal alignment against x, vertical against y
    /// (Top = top of the ascender, Baseline = the baseline, Bottom = bottom of the descender).
    /// `rotated` = true draws it reading bottom-to-top (90 degrees counter-clockwise), anchored
    /// the same way relative to the rotated box.
    void draw(Image& img, std::string_view text, int x, int y, int px, const Rgb& color,
              HAlign h = HAlign::Left, VAlign v = VAlign::Baseline, bool rotated = false);

private:
    struct Glyph {
        int left = 0, top = 0, w = 0, h = 0, advance = 0;
        std::vector<std::uint8_t> alpha;
    };
    const Glyph& glyph(char32_t cp, int px);
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

/// Blends `color` into pixel (x, y) of `img` with coverage `a` (0..255); clips at the border.
void blendPixel(Image& img, int x, int y, const Rgb& color, int a);
/// Fills the rectangle [x0, x1) x [y0, y1) (clipped).
void fillRect(Image& img, int x0, int y0, int x1, int y1, const Rgb& color);
/// One-pixel rectangle outline around [x0, x1) x [y0, y1).
void strokeRect(Image& img, int x0, int y0, int x1, int y1, const Rgb& color, int thickness = 1);

} // namespace sph::render
