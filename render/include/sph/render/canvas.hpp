#pragma once
// 2D drawing for overlays and figure sheets through cairo: one code path for raster (onto an
// sph::Image) and vector output (PDF, SVG). Text is DejaVu Sans as fontconfig matches it, set
// unhinted with kerning, so that a label has the same width in a PNG and in a PDF.
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "sph/image.hpp"
#include "sph/render/colormap.hpp"

namespace sph::render {

enum class HAlign { Left, Center, Right };
enum class VAlign { Top, Middle, Baseline, Bottom };

/// Path of the font file used for all text: fontconfig's match for "DejaVu Sans". Throws
/// sph::Error naming the Debian package (fonts-dejavu-core) when there is none.
const std::string& labelFontPath();

enum class VectorFormat { Pdf, Svg };

/// A drawing surface. Coordinates are "pixels": on an Image they are its pixels (x right, y down,
/// pixel (i, j) covers [i, i+1) x [j, j+1)); on a PDF or SVG page the same numbers are scaled by
/// 72 / dpi to points, so a layout computed for an Image prints at `dpi` unchanged.
class Canvas {
public:
    /// Draws onto `img` (3 channels). The pixels are copied in now and back by finish() (or the
    /// destructor); `img` must outlive the Canvas and not be touched meanwhile.
    explicit Canvas(Image& img);
    /// Draws in place onto `width` x `height` pixels in cairo's RGB24 layout (sph::XrgbFrame:
    /// one native-endian 0xXXRRGGBB word per pixel, rows `stride` bytes apart, stride a multiple
    /// of 4 and at least 4 * width): nothing is copied in or out; the buffer must outlive the
    /// Canvas, and holds the drawing after finish().
    Canvas(std::uint8_t* xrgb, int width, int height, int stride);
    /// A PDF or SVG file of width x height pixels printed at `dpi` (page size width * 72 / dpi
    /// points). Written by finish(); throws sph::IoError when the file cannot be written.
    Canvas(const std::string& path, VectorFormat format, double width, double height, double dpi);
    ~Canvas();
    Canvas(const Canvas&) = delete;
    Canvas& operator=(const Canvas&) = delete;

    /// Raster: copies the drawing back into the Image. Vector: completes and closes the file.
    /// Called once; later drawing calls are errors.
    void finish();
    bool isVector() const;
    /// Size in canvas units (pixels).
    double width() const;
    double height() const;

    /// Advance width of `text` at `px` pixels per em (kerning applied).
    double textWidth(std::string_view text, double px);
    /// The font's ascender and descender (both positive) at `px`.
    double ascent(double px);
    double descent(double px);
    /// Draws UTF-8 `text` with its anchor at (x, y): horizontal alignment against x, vertical
    /// against y (Top = top of the ascender, Baseline = the baseline, Bottom = bottom of the
    /// descender). `rotated` = reading bottom to top (90 degrees counter-clockwise), anchored
    /// the same way relative to the rotated box. In PDF and SVG the text stays text (glyphs of
    /// an embedded font subset).
    void text(std::string_view text, double x, double y, double px, const Rgb& color,
              HAlign h = HAlign::Left, VAlign v = VAlign::Baseline, bool rotated = false);

    /// Fills [x0, x1) x [y0, y1).
    void fillRect(double x0, double y0, double x1, double y1, const Rgb& color);
    /// Outline of width `t` drawn outside the rectangle [x0, x1) x [y0, y1).
    void strokeRect(double x0, double y0, double x1, double y1, const Rgb& color, double t = 1);
    /// A filled polygon; with `outline_width` > 0 also its outline in `outline` (centred on the
    /// edges, mitred corners).
    void polygon(const std::vector<std::pair<double, double>>& pts, const Rgb& fill,
                 double outline_width = 0, const Rgb& outline = {0, 0, 0});
    /// A closed outline through `pts` of width `width`, mitred corners.
    void outline(const std::vector<std::pair<double, double>>& pts, const Rgb& color, double width);
    /// A filled disc of radius r centred on (x, y).
    void disc(double x, double y, double r, const Rgb& color);
    /// `img` painted with its top-left pixel at (x, y), one image pixel per unit, no smoothing.
    /// In PDF and SVG it is embedded as a raster image.
    void image(const Image& img, double x, double y);
    /// `img` stretched over [x0, x1) x [y0, y1), nearest-neighbour.
    void image(const Image& img, double x0, double y0, double x1, double y1);
    /// Drawing is limited to [x0, x1) x [y0, y1) until resetClip().
    void clip(double x0, double y0, double x1, double y1);
    void resetClip();

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

} // namespace sph::render
