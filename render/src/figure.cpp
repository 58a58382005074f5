// Figure sheets: one layout, drawn onto an image (panels rendered by GL, blitted) or onto a PDF or
// SVG page (panels as vector discs, or the field image embedded), overlays through one Canvas
// code path for both.
#include "sph/render/figure.hpp"

#include "palette.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>

#include "sph/error.hpp"

namespace sph::render {

namespace {

struct Sizes {
    double k = 1; // pixels per point
    double f = 0, ft = 0, ftitle = 0, lw = 1, tick_len = 4, pad = 4;
};

Sizes sizesFor(double dpi) {
    Sizes z;
    z.k = dpi / 72.0;
    z.f = kFigureLabelPt * z.k;
    z.ft = kFigureTickPt * z.k;
    z.ftitle = kFigureTitlePt * z.k;
    z.lw = std::max(1.0, std::round(0.5 * z.k)); // 0.5 pt, whole pixels so the lines stay crisp
    z.tick_len = std::round(2.5 * z.k);
    z.pad = std::round(0.6 * z.f);
    return z;
}

AxesStyle axesStyle(const Sizes& z, const PixelRect& box) {
    AxesStyle ax;
    ax.font_px = z.f;
    ax.tick_px = z.ft;
    ax.line = z.lw;
    ax.tick_len = z.tick_len;
    ax.x_ticks = std::clamp(static_cast<int>(box.width() / (4.5 * z.ft)), 2, 8);
    ax.y_ticks = std::clamp(static_cast<int>(box.height() / (2.5 * z.ft)), 2, 6);
    return ax;
}

ColorbarStyle barStyle(const Sizes& z, const ColorExtend& e) {
    ColorbarStyle cb;
    cb.font_px = z.f;
    cb.tick_px = z.ft;
    cb.line = z.lw;
    cb.extend = e;
    return cb;
}

std::string panelLetter(int i) {
    std::string s = "(";
    if (i >= 26) {
        s += static_cast<char>('a' + i / 26 - 1);
    }
    s += static_cast<char>('a' + i % 26);
    return s + ")";
}

/// The part of the world a panel shows: the domain box with a margin of 1% of its width on
/// every side, so that splashes just above the walls stay inside the axes.
WorldBox panelWorld(const Snapshot& snap) {
    WorldBox w = domainBox(snap);
    const double m = 0.01 * (w.xmax - w.xmin);
    return {w.xmin - m, w.ymin - m, w.xmax + m, w.ymax + m};
}

/// Camera putting the world box `w` onto the pixel box `b` (same scale in x and y).
Camera cameraFor(const WorldBox& w, const PixelRect& b) {
    Camera c;
    c.metres_per_pixel = (w.xmax - w.xmin) / b.width();
    c.origin_x = w.xmin - b.x0 * c.metres_per_pixel;
    // Centre the box vertically in its rounded pixel height.
    const double extra = b.height() * c.metres_per_pixel - (w.ymax - w.ymin);
    c.origin_y = w.ymax + 0.5 * extra + b.y0 * c.metres_per_pixel;
    return c;
}

/// The same camera relative to the box's own top-left pixel (a panel image of the box's size).
Camera localCamera(const Camera& c, const PixelRect& b) {
    Camera l = c;
    l.origin_x = c.origin_x + b.x0 * c.metres_per_pixel;
    l.origin_y = c.origin_y - b.y0 * c.metres_per_pixel;
    return l;
}

/// The world box each panel shows: its own (panelWorld), or with `shared` the union of all.
std::vector<WorldBox> panelWorlds(const std::vector<Snapshot>& panels, bool shared) {
    std::vector<WorldBox> w;
    for (const Snapshot& p : panels)
        w.push_back(panelWorld(p));
    if (shared && !w.empty()) {
        WorldBox u = w.front();
        for (const WorldBox& b : w) {
            u.xmin = std::min(u.xmin, b.xmin);
            u.ymin = std::min(u.ymin, b.ymin);
            u.xmax = std::max(u.xmax, b.xmax);
            u.ymax = std::max(u.ymax, b.ymax);
        }
        std::fill(w.begin(), w.end(), u);
    }
    return w;
}

/// The most caption lines of any panel in [first, last) (panels past the captions have none).
std::size_t captionLines(const FigureOptions& o, std::size_t first, std::size_t last) {
    std::size_t n = 0;
    for (std::size_t i = first; i < last && i < o.captions.size(); ++i)
        n = std::max(n, o.captions[i].size());
    return n;
}

/// Height of one caption line at label size `f`.
double captionStep(Canvas& cv, double f) {
    return 1.1 * (cv.ascent(f) + cv.descent(f));
}

/// `text` cut at a UTF-8 character boundary and ended with "..." so it is at most `width` wide.
std::string fitted(Canvas& cv, const std::string& text, double px, double width) {
    if (cv.textWidth(text, px) <= width)
        return text;
    std::string t = text;
    while (!t.empty()) {
        do
            t.pop_back();
        while (!t.empty() && (static_cast<unsigned char>(t.back()) & 0xC0) == 0x80);
        if (!t.empty() && (static_cast<unsigned char>(t.back()) & 0x80))
            t.pop_back(); // the lead byte of the character just cut
        if (cv.textWidth(t + "...", px) <= width)
            return t + "...";
    }
    return "";
}

/// Overlays of the sheet (everything but the panels' contents).
void drawOverlays(Canvas& cv, const FigureLayout& L, const std::vector<Snapshot>& panels,
                  const RenderSettings& s, const std::string& title, int cols,
                  const FigureOptions& opt) {
    const Sizes z = sizesFor(L.dpi);
    const int n = static_cast<int>(panels.size());
    const int rows = (n + cols - 1) / cols;
    for (int i = 0; i < n; ++i) {
        const PixelRect& b = L.boxes[i];
        const int r = i / cols, c = i % cols;
        if (s.gauges && opt.panel_gauges.empty()) {
            drawGaugeMarkers(cv, b, L.cameras[i], s, 0.8 * z.f);
        } else if (s.gauges) {
            RenderSettings moved = s;
            moved.gauge_markers = opt.panel_gauges[static_cast<std::size_t>(i)];
            drawGaugeMarkers(cv, b, L.cameras[i], moved, 0.8 * z.f);
        }
        if (s.figure_axes) {
            AxesStyle ax = axesStyle(z, b);
            ax.y_labels = ax.y_title = c == 0;
            // "x (m)" under the bottom panel of each column.
            ax.x_title = r == rows - 1 || i + cols >= n;
            drawAxes(cv, b, L.cameras[i], ax);
        }
        // Label line: "(a)  t = 0.30 s" just above the box.
        const double y = b.y0 - (s.figure_axes ? z.lw : 0) - 0.35 * z.f;
        double x = b.x0;
        if (s.panel_letters) {
            const std::string letter = panelLetter(i);
            cv.text(letter, x, y, z.f, kText, HAlign::Left, VAlign::Bottom);
            x += cv.textWidth(letter, z.f) + 0.6 * z.f;
        }
        if (s.time_label) {
            const std::string t = timeLabel(panels[i].time);
            cv.text(t, x, y, z.f, kText, HAlign::Left, VAlign::Bottom);
            x += cv.textWidth(t, z.f) + 0.6 * z.f;
        }
        if (i < static_cast<int>(opt.notes.size()) && !opt.notes[i].text.empty()) {
            const PanelCaption& note = opt.notes[i];
            cv.text(fitted(cv, note.text, z.f, b.x1 - x), x, y, z.f, note.alert ? kAlert : kText,
                    HAlign::Left, VAlign::Bottom);
        }
        if (i < static_cast<int>(opt.captions.size())) {
            const auto& lines = opt.captions[i];
            const bool label_line = s.time_label || s.panel_letters;
            const double step = captionStep(cv, z.f);
            for (std::size_t k = 0; k < lines.size(); ++k) {
                const double yk = y - step * double(lines.size() - k - (label_line ? 0 : 1));
                cv.text(fitted(cv, lines[k].text, z.f, b.width()), b.x0, yk, z.f,
                        lines[k].alert ? kAlert : kText, HAlign::Left, VAlign::Bottom);
            }
        }
    }
    if (!title.empty()) {
        cv.text(title, L.width / 2.0, z.pad, z.ftitle, kText, HAlign::Center, VAlign::Top);
    }
    if (!L.colorbar.empty()) {
        drawColorbar(cv, L.colorbar, s, barStyle(z, L.extend));
    }
}

} // namespace

FigureLayout figureLayout(const std::vector<Snapshot>& panels, const RenderSettings& s,
                          const std::string& title, const FigureOptions& opt) {
    if (panels.empty()) {
        throw InputError("figure: no panels to compose; list at least one time in output.times");
    }
    if (opt.columns < 1) {
        throw InputError("figure: columns = " + std::to_string(opt.columns) +
                         " must be at least 1");
    }
    if (!(opt.dpi > 0)) {
        throw InputError("figure: dpi must be positive");
    }
    const int n = static_cast<int>(panels.size());
    const int cols = std::min(opt.columns, n);
    const int rows = (n + cols - 1) / cols;
    const int W = opt.width_px;
    const Sizes z = sizesFor(opt.dpi);
    Image scratch(1, 1, 3);
    Canvas m(scratch); // text measurements only

    FigureLayout L;
    L.width = W;
    L.dpi = opt.dpi;
    L.label_px = z.f;
    L.tick_px = z.ft;
    L.title_px = z.ftitle;
    L.line = z.lw;
    const bool bar = s.colorbar && s.style != RenderStyle::Paper;
    const bool axes = s.figure_axes;
    const double tick_h = m.ascent(z.ft) + m.descent(z.ft);
    const double label_h = m.ascent(z.f) + m.descent(z.f);
    const int title_band =
        title.empty() ? 0 : static_cast<int>(std::lround(z.pad + 1.25 * z.ftitle));
    const bool top_labels = s.time_label || s.panel_letters;
    // Each row's band above its boxes: the label line and the row's captions (a row whose
    // panels have none, such as the later rows of a comparison captioned once at the top, gets
    // no room for them).
    std::vector<int> label_band(static_cast<std::size_t>(rows));
    for (int r = 0; r < rows; ++r) {
        const std::size_t caption_lines =
            captionLines(opt, std::size_t(r * cols), std::size_t(std::min(n, (r + 1) * cols)));
        const double captions_h =
            caption_lines > 0 ? double(caption_lines - (top_labels ? 0 : 1)) * captionStep(m, z.f) +
                                    (top_labels ? 0 : label_h + 0.35 * z.f)
                              : 0;
        label_band[std::size_t(r)] = static_cast<int>(std::lround(
            (top_labels ? 0.5 * z.pad + label_h + 0.35 * z.f : 0.5 * z.pad) + captions_h));
    }
    // Below a box: ticks and their labels; under the bottom row also "x (m)".
    const int below = axes ? static_cast<int>(std::lround(z.lw + z.tick_len + 0.15 * z.ft + tick_h))
                           : static_cast<int>(std::lround(0.3 * z.f));
    const int x_title = axes ? static_cast<int>(std::lround(label_h)) : 0;
    const int row_gap = static_cast<int>(std::lround(0.4 * z.f));
    const int bar_w = static_cast<int>(std::lround(0.9 * z.f));
    const int bar_gap = static_cast<int>(std::lround(1.0 * z.f));

    // Two passes: the tick labels' widths depend on the boxes' size, the boxes on the margins.
    const std::vector<WorldBox> worlds = panelWorlds(panels, opt.shared_world);
    const WorldBox world = worlds.front();
    double y_label_w = m.textWidth("0.0", z.ft), x_label_w = m.textWidth("0.0", z.ft);
    double bar_label_w = m.textWidth("0.0", z.ft);
    int box_w = 0, box_h = 0, left = 0, gap = 0, right = 0;
    for (int pass = 0; pass < 2; ++pass) {
        left = static_cast<int>(std::ceil(axes ? z.pad + label_h + 0.25 * z.f + y_label_w +
                                                     0.2 * z.ft + z.tick_len + z.lw
                                               : z.pad));
        gap = static_cast<int>(std::ceil(axes ? x_label_w + 0.8 * z.f : 0.8 * z.f));
        const double tick_len = std::max(3.0, std::round(z.ft / 3));
        right = bar ? static_cast<int>(
                          std::ceil(bar_gap + bar_w + tick_len + z.ft / 3 + bar_label_w + z.pad))
                    : static_cast<int>(z.pad);
        box_w = (W - left - right - (cols - 1) * gap) / cols;
        if (box_w < 32) {
            throw InputError("figure: a sheet " + std::to_string(W) + " px wide at " +
                             std::to_string(opt.dpi) + " dpi leaves " + std::to_string(box_w) +
                             " px per panel; widen output.figure_width(_cm) or use fewer columns");
        }
        box_h = std::max(16, static_cast<int>(std::lround(box_w * (world.ymax - world.ymin) /
                                                          (world.xmax - world.xmin))));
        const PixelRect probe{0, 0, box_w, box_h};
        const Camera cam = cameraFor(world, probe);
        const AxesStyle ax = axesStyle(z, probe);
        y_label_w = tickLabelWidth(m, probe, cam, ax, true);
        x_label_w = tickLabelWidth(m, probe, cam, ax, false);
        int bar_h = rows * box_h + (rows - 1) * (below + row_gap) - 2 * extendLength(bar_w);
        for (int r = 1; r < rows; ++r)
            bar_h += label_band[std::size_t(r)];
        bar_label_w = bar ? colorbarLabelWidth(m, bar_h, s, barStyle(z, {})) : 0;
    }
    // Centre the grid in the width left by the margins.
    const int content_w = cols * box_w + (cols - 1) * gap;
    const int x_start = left + std::max(0, (W - left - right - content_w) / 2);
    int y = title_band;
    for (int r = 0; r < rows; ++r) {
        y += label_band[std::size_t(r)];
        for (int c = 0; c < cols && r * cols + c < n; ++c) {
            const int x = x_start + c * (box_w + gap);
            const PixelRect b{x, y, x + box_w, y + box_h};
            L.boxes.push_back(b);
            L.cameras.push_back(cameraFor(worlds[r * cols + c], b));
        }
        y += box_h + below + (r + 1 < rows ? row_gap : 0);
    }
    L.height = y + x_title + static_cast<int>(z.pad);
    if (bar) {
        for (const Snapshot& p : panels) {
            L.extend |= colorExtend(p, s);
        }
        const int tri = extendLength(bar_w);
        const int x0 = x_start + content_w + bar_gap;
        L.colorbar = {x0, L.boxes.front().y0 + tri, x0 + bar_w, L.boxes.back().y1 - tri};
    }
    m.finish();
    return L;
}

Image composeFigure(Renderer& renderer, const std::vector<Snapshot>& panels,
                    const RenderSettings& settings, const std::string& title,
                    const FigureOptions& options) {
    const FigureLayout L = figureLayout(panels, settings, title, options);
    Image sheet(L.width, L.height, 3, 255);
    for (std::size_t i = 0; i < panels.size(); ++i) {
        const PixelRect& b = L.boxes[i];
        const Image panel = renderer.drawScene(panels[i], settings, b.width(), b.height(),
                                               localCamera(L.cameras[i], b));
        for (int y = 0; y < panel.height; ++y) {
            std::memcpy(sheet.at(b.x0, b.y0 + y), panel.at(0, y),
                        static_cast<std::size_t>(panel.width) * 3);
        }
    }
    Canvas cv(sheet);
    drawOverlays(cv, L, panels, settings, title, std::min(options.columns, int(panels.size())),
                 options);
    cv.finish();
    return sheet;
}

Image composeFigure(Renderer& renderer, const std::vector<Snapshot>& panels,
                    const RenderSettings& settings, const std::string& title, int columns,
                    int width_px) {
    FigureOptions o;
    o.columns = columns;
    o.width_px = width_px;
    return composeFigure(renderer, panels, settings, title, o);
}

void writeFigure(const std::string& path, VectorFormat format, Renderer& renderer,
                 const std::vector<Snapshot>& panels, const RenderSettings& settings,
                 const std::string& title, const FigureOptions& options) {
    const FigureLayout L = figureLayout(panels, settings, title, options);
    Canvas cv(path, format, L.width, L.height, options.dpi);
    cv.fillRect(0, 0, L.width, L.height, {255, 255, 255});
    const bool paper = settings.style == RenderStyle::Paper;
    const Rgb background = paper ? Rgb{255, 255, 255} : parseHexColor(settings.background);
    for (std::size_t i = 0; i < panels.size(); ++i) {
        const PixelRect& b = L.boxes[i];
        if (settings.mode == RenderMode::Field) {
            cv.image(renderer.drawScene(panels[i], settings, b.width(), b.height(),
                                        localCamera(L.cameras[i], b)),
                     b.x0, b.y0);
            continue;
        }
        cv.clip(b.x0, b.y0, b.x1, b.y1);
        cv.fillRect(b.x0, b.y0, b.x1, b.y1, background);
        for (const Disc& d : particleDiscs(panels[i], settings, L.cameras[i])) {
            cv.disc(d.x, d.y, d.r, d.color);
        }
        cv.resetClip();
    }
    drawOverlays(cv, L, panels, settings, title, std::min(options.columns, int(panels.size())),
                 options);
    cv.finish();
}

} // namespace sph::render
