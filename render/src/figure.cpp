// Figure sheet composition on the CPU from individually rendered panels.
#include "sph/render/figure.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "sph/error.hpp"

namespace sph::render {

namespace {

constexpr Rgb kText{25, 25, 25};

void blit(Image& dst, const Image& src, int x0, int y0) {
    for (int y = 0; y < src.height; ++y) {
        const int dy = y0 + y;
        if (dy < 0 || dy >= dst.height) {
            continue;
        }
        for (int x = 0; x < src.width; ++x) {
            const int dx = x0 + x;
            if (dx < 0 || dx >= dst.width) {
                continue;
            }
            std::memcpy(dst.at(dx, dy), src.at(x, y), 3);
        }
    }
}

} // namespace

Image composeFigure(Renderer& renderer, const std::vector<Snapshot>& panels,
                    const RenderSettings& settings, const std::string& title, int columns,
                    int width_px) {
    if (panels.empty()) {
        throw InputError("figure: no panels to compose; list at least one time in output.times");
    }
    if (columns < 1) {
        throw InputError("figure: columns = " + std::to_string(columns) + " must be at least 1");
    }
    const int n = static_cast<int>(panels.size());
    const int cols = std::min(columns, n);
    const int rows = (n + cols - 1) / cols;
    const int W = std::max(width_px, 1800);
    const int f = std::clamp(W / 75, 14, 48);
    const int pad = f;
    const int gap = f / 2 + 2;
    const bool bar = settings.colorbar && settings.style != "paper";
    const int bar_w = std::max(12, f);
    const int right = bar ? pad + bar_w + 5 * f : 0;
    const int title_band = title.empty() ? pad : static_cast<int>(std::lround(2.6 * f));
    const int label_band = settings.time_label ? static_cast<int>(std::lround(1.7 * f)) : 0;
    const int pw = std::max(32, (W - 2 * pad - right - (cols - 1) * gap) / cols);

    // Panels: no colour bar, title or own time label; the sheet draws those.
    RenderSettings ps = settings;
    ps.colorbar = false;
    ps.title.clear();
    ps.time_label = false;
    // Pick the panel height so the fitted domain fills the panel width.
    int ph = pw;
    {
        const FrameLayout probe = computeLayout(pw, pw, panels.front(), ps);
        const double domain_aspect =
            static_cast<double>(probe.domain.height()) / std::max(1, probe.domain.width());
        const int plot_w = probe.plot.width();
        const int need = static_cast<int>(std::ceil(plot_w * domain_aspect * 1.02));
        ph = std::max(32, pw - probe.plot.height() + need);
    }
    const int H = title_band + rows * (label_band + ph) + (rows - 1) * gap + pad;
    Image sheet(W, H, 3, 255);
    TextRenderer& text = renderer.text();

    int content_w = cols * pw + (cols - 1) * gap;
    const int x_start = pad + (W - 2 * pad - right - content_w) / 2;
    for (int i = 0; i < n; ++i) {
        const int r = i / cols, c = i % cols;
        const int x = x_start + c * (pw + gap);
        const int y = title_band + r * (label_band + ph + gap);
        const Image panel = renderer.draw(panels[i], ps, pw, ph);
        blit(sheet, panel, x, y + label_band);
        if (settings.time_label) {
            const FrameLayout L = computeLayout(pw, ph, panels[i], ps);
            text.draw(sheet, timeLabel(panels[i].time), x + L.domain.x0, y + label_band - f / 4, f,
                      kText, HAlign::Left, VAlign::Bottom);
        }
    }
    if (!title.empty()) {
        text.draw(sheet, title, W / 2, title_band / 2, static_cast<int>(std::lround(f * 1.25)),
                  kText, HAlign::Center, VAlign::Middle);
    }
    if (bar) {
        const int y0 = title_band + label_band + static_cast<int>(1.6 * f);
        const int y1 = H - pad - static_cast<int>(0.5 * f);
        const int x0 = x_start + content_w + pad;
        PixelRect rect{x0, y0, x0 + bar_w, std::max(y0 + 8 * f, y1)};
        if (rows == 1) { // keep a single row's bar to the panel height
            rect.y0 = title_band + label_band + std::max(static_cast<int>(1.6 * f), ph / 12);
            rect.y1 = title_band + label_band + ph - ph / 12;
        }
        drawColorbar(sheet, text, rect, settings, f);
    }
    return sheet;
}

} // namespace sph::render
