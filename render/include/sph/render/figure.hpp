#pragma once
// Figure sheets: several snapshots side by side for a paper or a report, as a PNG-ready image or
// as a PDF / SVG file with the same layout.
#include <string>
#include <vector>

#include "sph/image.hpp"
#include "sph/render/canvas.hpp"
#include "sph/render/renderer.hpp"

namespace sph::render {

/// Text sizes on a sheet, in points (1/72 inch): at the sheet's dpi a label is pt * dpi / 72
/// pixels per em, so the printed size does not depend on the pixel width.
inline constexpr double kFigureLabelPt = 8;   ///< time labels, panel letters, axis titles, caption
inline constexpr double kFigureTickPt = 7;    ///< tick labels
inline constexpr double kFigureTitlePt = 9.5; ///< the title

/// A line of text above a figure panel; an alert line is drawn in red (e.g. a panel that shows
/// an earlier snapshot than the sheet's time).
struct PanelCaption {
    std::string text;
    bool alert = false;
};

struct FigureOptions {
    int columns = 3;
    /// Sheet width in pixels; printed at `dpi` it is width_px / dpi inches wide (2008 px at
    /// 300 dpi = 17 cm).
    int width_px = 2008;
    double dpi = 300;
    /// Lines drawn above each panel (index as the panels), top to bottom, over its "(a)  t = ..."
    /// line; a line wider than its panel is shortened with "...". Empty: none; a panel past the
    /// end of the list has none. Every panel of a row gets room for the row's longest list, so
    /// the panels of a row stay in line (rows without captions get no room for them).
    std::vector<std::vector<PanelCaption>> captions;
    /// Text after each panel's "t = ..." on its label line (index as the panels; empty text:
    /// none), shortened with "..." to the panel's width.
    std::vector<PanelCaption> notes;
    /// Every panel at one scale and one world box, the union of the panels' domain boxes (runs
    /// of different domains side by side); false: each panel its own box, sized as the first.
    bool shared_world = false;
    /// The gauge markers of each panel (index as the panels), where they differ from the
    /// settings' (gauges riding on moving bodies); empty: the settings' on every panel.
    std::vector<std::vector<GaugeSpec>> panel_gauges;
};

/// Where everything goes on a sheet (pixels, y down).
struct FigureLayout {
    int width = 0, height = 0;
    double dpi = 300;
    double label_px = 0, tick_px = 0, title_px = 0; ///< text sizes (pixels per em)
    double line = 1;                                ///< frame and tick width
    std::vector<PixelRect> boxes;                   ///< each panel's domain box on the sheet
    std::vector<Camera> cameras;                    ///< metres -> sheet pixels, per panel
    PixelRect colorbar;                             ///< empty when none
    ColorExtend extend;                             ///< over all panels
};

/// The layout composeFigure and writeFigure use. A grid of panels (row-major, `columns` per
/// row, fewer when there are fewer panels), each the domain box (domainBox) grown by 1% of its
/// width on every side, at one scale,
/// "(a)" (settings.panel_letters) and "t = ..." (settings.time_label) above it; with
/// settings.figure_axes a frame with ticks in metres around each box, tick labels below every
/// box and left of the first column, "x (m)" under the bottom row, "y (m)" left of the first
/// column; one colour bar at the right (settings.colorbar, style "color") with extend
/// triangles when any panel's fluid leaves the range; `title` centred on top (empty = none);
/// options.captions above the label lines.
/// Throws sph::InputError for no panels, columns < 1, or a sheet too narrow for its panels.
FigureLayout figureLayout(const std::vector<Snapshot>& panels, const RenderSettings& settings,
                          const std::string& title, const FigureOptions& options);

/// The sheet as an image (white background), panels drawn by `renderer`.
Image composeFigure(Renderer& renderer, const std::vector<Snapshot>& panels,
                    const RenderSettings& settings, const std::string& title,
                    const FigureOptions& options);
/// Older form: columns and width, 300 dpi.
Image composeFigure(Renderer& renderer, const std::vector<Snapshot>& panels,
                    const RenderSettings& settings, const std::string& title, int columns,
                    int width_px);

/// The same sheet as a PDF or SVG file at options.dpi (page width_px * 72 / dpi points): text
/// as text, particles as vector discs; in field mode (render.mode = "field") each panel's field
/// image, drawn by `renderer`, embedded as a raster at the sheet's resolution. Throws
/// sph::IoError when the file cannot be written.
void writeFigure(const std::string& path, VectorFormat format, Renderer& renderer,
                 const std::vector<Snapshot>& panels, const RenderSettings& settings,
                 const std::string& title, const FigureOptions& options);

} // namespace sph::render
