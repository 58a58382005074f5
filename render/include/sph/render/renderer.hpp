#pragma once
// Snapshot -> Image: particles (or the SPH-interpolated field) drawn with OpenGL (headless: EGL
// or OSMesa), overlays (colour bar, labels, axes) drawn on the CPU image after read-back.
#include <memory>
#include <string>

#include "sph/image.hpp"
#include "sph/render/colormap.hpp"
#include "sph/render/gl_context.hpp"
#include "sph/render/text.hpp"
#include "sph/render_settings.hpp"
#include "sph/snapshot.hpp"

namespace sph::render {

/// Pixel rectangle [x0, x1) x [y0, y1), y down, top-left origin (as in sph::Image).
struct PixelRect {
    int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
    int width() const { return x1 - x0; }
    int height() const { return y1 - y0; }
    bool empty() const { return x1 <= x0 || y1 <= y0; }
};

/// Metres -> continuous pixel coordinates. x grows right, y grows down; pixel (i, j) covers
/// [i, i+1) x [j, j+1), so a point lands on pixel (floor(px(x)), floor(py(y))). The same
/// metres-per-pixel in x and y keeps the aspect ratio.
struct Camera {
    double origin_x = 0; ///< world x (m) at continuous pixel x = 0
    double origin_y = 0; ///< world y (m) at continuous pixel y = 0 (the top edge)
    double metres_per_pixel = 1;
    double px(double x) const { return (x - origin_x) / metres_per_pixel; }
    double py(double y) const { return (origin_y - y) / metres_per_pixel; }
};

/// Where everything goes in a frame.
struct FrameLayout {
    int width = 0, height = 0;
    int font_px = 12;   ///< base text size
    PixelRect plot;     ///< area the domain is fitted into (frame minus label/colour-bar bands)
    PixelRect domain;   ///< pixel box of the fitted domain: bounds grown by half a particle
    PixelRect colorbar; ///< the colour bar (or type legend) itself; empty when not drawn
    Camera camera;
};

/// The colour scale of a frame, resolved from the settings.
struct ColorScale {
    std::string quantity;      ///< "pressure", "speed", "density" or "type"
    double min = 0, max = 1;   ///< range in SI units; [0, 1] when range_min == range_max
    bool defaulted = false;    ///< true when range_min == range_max and [0, 1] was used instead
    double display_factor = 1; ///< SI -> label units (pressure: 1e-3, Pa -> kPa)
    std::string label;         ///< colour bar caption with unit, e.g. "p (kPa)"
};

/// Resolves color_by and the range; throws sph::InputError for an unknown color_by.
ColorScale colorScale(const RenderSettings& s);

/// Frame layout for a `width` x `height` image of a domain `bounds` (metres). The domain box is
/// `bounds` grown by half the larger particle spacing (so wall particles' discs fit), fitted into
/// `plot` with a 2% margin, centred, aspect ratio kept.
FrameLayout computeLayout(int width, int height, const Snapshot& snap, const RenderSettings& s);

/// Draws the vertical colour bar (gradient bottom = min to top = max, outline, ticks, labels,
/// caption above) into `bar` of `img`; for color_by = "type" draws a fluid/boundary legend.
void drawColorbar(Image& img, TextRenderer& text, const PixelRect& bar, const RenderSettings& s,
                  int font_px);

/// "t = 0.30 s"
std::string timeLabel(double t);

/// Renders snapshots. Owns a headless GL context (made current on each draw, so several
/// Renderers may live in one thread) and a text renderer.
///
/// Drawing rules:
///  - fluid particles are discs of diameter snapshot.dx, boundary particles of diameter
///    snapshot.boundary_spacing, anti-aliased over one pixel (exact-coverage ramp); discs are
///    never drawn smaller than 1 px across so very fine runs stay visible.
///  - style "color": fluid coloured by color_by through colormap over [range_min, range_max]
///    (when they are equal, [0, 1] in SI units is used: the caller should set a real range);
///    color_by "type" paints fluid in the map's t = 0.35 colour and draws a legend instead of a
///    colour bar. Boundary particles use boundary_color; the background is `background`.
///  - style "paper": black particles on white, no colour map or colour bar, fluid discs drawn at
///    75% of dx so the particle lattice stays readable in print, walls at full spacing.
///  - mode "field" (render.mode): instead of discs, the fluid is the colour quantity interpolated
///    with the run's kernel onto the pixels (Shepard-normalised, sph/render/field.hpp), drawn
///    where the interpolated fluid fraction reaches field_threshold, with a one-pixel coverage
///    ramp across that contour; boundary particles are drawn on top as discs. color_by "type"
///    and style "paper" fill the fluid in one colour (type colour, black).
///  - overlays: colour bar (colorbar), "t = 0.30 s" (time_label), title, axes in metres (axes).
/// The output is byte-identical for the same input whatever LP_NUM_THREADS is.
class Renderer {
public:
    /// Frame size for draw(snapshot, settings); settings.width/height are not consulted (the
    /// caller constructs the Renderer from them), nor settings.backend: the first constructor
    /// draws with createHeadlessContext("auto"), the second with the context given (e.g.
    /// createHeadlessContext(settings.backend)).
    explicit Renderer(int width, int height);
    Renderer(int width, int height, std::unique_ptr<GlContext> context);
    ~Renderer();
    Renderer(const Renderer&) = delete;
    Renderer& operator=(const Renderer&) = delete;

    /// One full frame at the Renderer's size. Throws sph::InputError for an inconsistent
    /// snapshot or bad settings, sph::Error for GL failures.
    Image draw(const Snapshot& snap, const RenderSettings& s);
    /// The same at any size (figure panels).
    Image draw(const Snapshot& snap, const RenderSettings& s, int width, int height);

    FrameLayout layout(const Snapshot& snap, const RenderSettings& s) const {
        return computeLayout(width_, height_, snap, s);
    }
    int width() const { return width_; }
    int height() const { return height_; }
    const GlContext& context() const { return *context_; }
    TextRenderer& text() { return *text_; }

private:
    struct Gl;
    int width_, height_;
    std::unique_ptr<GlContext> context_;
    std::unique_ptr<TextRenderer> text_;
    std::unique_ptr<Gl> gl_;
};

} // namespace sph::render
