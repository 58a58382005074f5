// Figure sheets for print: physical size (pHYs, label sizes in points), extend arrows of the
// colour bar, the PDF and SVG read back by real readers (poppler's pdftoppm, librsvg's
// rsvg-convert) against the PNG, and the movie frames' playback label.
#include <gtest/gtest.h>

#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <thread>

#include "sph/case_settings.hpp"
#include "sph/error.hpp"
#include "sph/media/compare.hpp"
#include "sph/media/png.hpp"
#include "sph/render/colormap.hpp"
#include "sph/render/figure.hpp"
#include "sph/render/renderer.hpp"
#include "synthetic_snapshot.hpp"

namespace fs = std::filesystem;
using namespace sph;
using namespace sph::render;

namespace {

Renderer& renderer() {
    static Renderer r(320, 240);
    return r;
}

fs::path scratch(const std::string& name) {
    const fs::path d = fs::current_path() / "figure_test_output";
    fs::create_directories(d);
    return d / name;
}

std::vector<Snapshot> panels(int n) {
    std::vector<Snapshot> v;
    for (int i = 0; i < n; ++i) {
        v.push_back(synth::makeDamBreak(0.02, 1.6, 0.8, 0.6, 0.6, 3, 0.1 * i));
    }
    return v;
}

RenderSettings settings() {
    RenderSettings s = sph::defaultSettings().render;
    s.range_min = 0;
    s.range_max = 5886; // rho0 g 0.6 m: the synthetic column's pressures lie inside
    s.panel_letters = true;
    return s;
}

bool isDark(const std::uint8_t* p) {
    return p[0] < 128 && p[1] < 128 && p[2] < 128;
}

/// Rows [y0, y1) x columns [x0, x1) holding dark pixels: the first and one past the last.
std::pair<int, int> inkRows(const Image& img, int x0, int x1, int y0, int y1) {
    int top = -1, bottom = -1;
    for (int y = y0; y < y1; ++y) {
        for (int x = x0; x < x1; ++x) {
            if (isDark(img.at(x, y))) {
                top = top < 0 ? y : top;
                bottom = y + 1;
                break;
            }
        }
    }
    return {top, bottom};
}

int run(const std::string& cmd) {
    return std::system(cmd.c_str());
}

} // namespace

// The PNG says how large it prints, and its text is at least 7 pt at that size: the time label's
// digits and the tick labels' digits are measured in pixels (DejaVu Sans digits are 0.73 em tall)
// against 7 pt at the dpi read back from the file's pHYs chunk.
TEST(Figure, PngCarriesDpiAndLabelsAreAtLeast7Points) {
    for (double dpi : {150.0, 300.0}) {
        FigureOptions o;
        o.dpi = dpi;
        o.width_px = static_cast<int>(std::lround(17 / 2.54 * dpi));
        const auto p = panels(3);
        const RenderSettings st = settings();
        const FigureLayout L = figureLayout(p, st, "Dam break", o);
        const Image fig = composeFigure(renderer(), p, st, "Dam break", o);
        ASSERT_EQ(fig.width, o.width_px);
        const fs::path path = scratch("dpi_" + std::to_string(int(dpi)) + ".png");
        media::writePng(path.string(), fig, dpi);
        const media::PngResolution res = media::readPngResolution(path.string());
        ASSERT_TRUE(res.present);
        EXPECT_TRUE(res.metre);
        EXPECT_EQ(res.x_per_unit, static_cast<std::uint32_t>(std::lround(dpi / 0.0254)));
        EXPECT_EQ(res.x_per_unit, res.y_per_unit);
        const double read_dpi = res.dpiX();
        EXPECT_NEAR(read_dpi, dpi, 0.013); // whole pixels per metre: +-0.5 of ~11811

        // 17 cm wide at the dpi read back.
        EXPECT_NEAR(fig.width / read_dpi * 2.54, 17.0, 0.01);
        // 7 pt at the dpi read back (which is the set dpi to 1e-4: the chunk's rounding).
        const double pt7 = 7.0 / 72.0 * read_dpi * (1 - 1e-4);
        EXPECT_GE(L.label_px, pt7);
        EXPECT_GE(L.tick_px, pt7);
        // Ink of "(a) t = 0.00 s": between the title band and the first box.
        const PixelRect& b = L.boxes[0];
        const auto [t0, t1] = inkRows(fig, b.x0, b.x0 + b.width() / 2,
                                      static_cast<int>(b.y0 - 1.6 * L.label_px), b.y0 - 2);
        ASSERT_GE(t0, 0);
        // The row is "(a) t = ..."; the brackets reach from ascender to descender (~1.1 em), so
        // the ink is at least the digits' 0.73 em of the label size.
        EXPECT_GE(t1 - t0, 0.72 * pt7) << "time label ink " << t1 - t0 << " px at " << dpi;
        // x tick labels below the first box (digits only: "0.0", "0.5", ...).
        const int below_ticks = b.y1 + static_cast<int>(L.line + std::round(2.5 * dpi / 72)) + 1;
        const auto [k0, k1] = inkRows(fig, b.x0 + 4, b.x1 - 4, below_ticks,
                                      static_cast<int>(below_ticks + 1.3 * L.tick_px));
        ASSERT_GE(k0, 0);
        EXPECT_GE(k1 - k0, 0.72 * pt7) << "tick label ink " << k1 - k0 << " px at " << dpi;
        EXPECT_LE(k1 - k0, 0.80 * L.tick_px); // and it is the digits, not the frame
    }
}

// Extend arrows: triangles beyond the colour bar's ends exactly when fluid values leave the
// range, in the end colours; none when every value is inside.
TEST(Figure, ColourBarExtendArrowsWhenValuesLeaveTheRange) {
    const auto p = panels(2);
    FigureOptions o;
    auto arrowPixels = [&](const RenderSettings& st, bool top) {
        const FigureLayout L = figureLayout(p, st, "", o);
        const Image fig = composeFigure(renderer(), p, st, "", o);
        const PixelRect& bar = L.colorbar;
        const int tri = extendLength(bar.width());
        const Rgb want = mapColor(st.colormap, top ? 1.0 : 0.0);
        int n = 0;
        // The middle third of the triangle's room, across the middle half of the bar's width.
        const int y0 = top ? bar.y0 - 2 * tri / 3 : bar.y1 + tri / 6;
        const int y1 = top ? bar.y0 - tri / 6 : bar.y1 + 2 * tri / 3;
        for (int y = y0; y < y1; ++y) {
            for (int x = bar.x0 + bar.width() / 4; x < bar.x1 - bar.width() / 4; ++x) {
                const std::uint8_t* q = fig.at(x, y);
                n +=
                    std::abs(q[0] - want[0]) + std::abs(q[1] - want[1]) + std::abs(q[2] - want[2]) <
                    30;
            }
        }
        return n;
    };
    RenderSettings inside = settings();
    EXPECT_FALSE(colorExtend(p[0], inside).above);
    EXPECT_FALSE(colorExtend(p[0], inside).below);
    EXPECT_EQ(arrowPixels(inside, true), 0);
    EXPECT_EQ(arrowPixels(inside, false), 0);
    RenderSettings narrow = settings();
    narrow.range_min = 1000; // the top of the column is below, its bottom above
    narrow.range_max = 3000;
    EXPECT_TRUE(colorExtend(p[0], narrow).above);
    EXPECT_TRUE(colorExtend(p[0], narrow).below);
    EXPECT_GT(arrowPixels(narrow, true), 20);
    EXPECT_GT(arrowPixels(narrow, false), 20);
    RenderSettings high = settings();
    high.range_max = 3000; // only above
    EXPECT_GT(arrowPixels(high, true), 20);
    EXPECT_EQ(arrowPixels(high, false), 0);
    // A movie frame draws them the same way.
    Renderer fr(640, 360);
    const Image with = fr.draw(p[0], narrow);
    const Image without = fr.draw(p[0], inside);
    EXPECT_GT(media::compareImages(with, without).differing_pixels, 0);
}

// The bar's ticks follow render.pressure_range (range_min/max): a range of -2 .. 8 kPa is
// labelled from -2 to 8.
TEST(Figure, ColourBarTicksFollowTheRange) {
    const auto p = panels(1);
    RenderSettings st = settings();
    st.range_min = -2000;
    st.range_max = 8000;
    Image scratch_img(1, 1, 3);
    Canvas m(scratch_img);
    ColorbarStyle cb;
    cb.tick_px = 20;
    // "-2" is the widest label of -2, 0, 2, 4, 6, 8.
    EXPECT_DOUBLE_EQ(colorbarLabelWidth(m, 400, st, cb), m.textWidth("-2", 20));
    st.range_min = 0;
    st.range_max = 50000;
    EXPECT_DOUBLE_EQ(colorbarLabelWidth(m, 400, st, cb), m.textWidth("50", 20));
    m.finish();
}

// The PDF and SVG are the PNG's layout: rasterised by poppler (pdftoppm) and librsvg
// (rsvg-convert) at the PNG's size they match it within a compareImages metric of 1e-3.
//
// Threshold: the measured scores are 2e-4..4e-4 for the PDF (a few hundred pixels: glyphs placed
// a pixel apart by poppler, and the overlapping small discs of filled obstacles, whose combined
// anti-aliasing differs between the GL and poppler rasterisers) and 0 for the SVG (librsvg
// draws with cairo). 1e-3 of this 2008 x ~600 sheet is ~1200 pixels: a missing panel (~10^5),
// a colour bar moved by its width or dropped (>10^4) or a missing time label (~1500) fail; a
// missing short tick label may not, which is why the PDF's text is also checked with pdftotext.
TEST(Figure, PdfAndSvgMatchThePng) {
    const auto p = panels(3);
    RenderSettings st = settings();
    st.range_max = 4000; // extend arrow on top, so it is compared too
    FigureOptions o;
    const Image png = composeFigure(renderer(), p, st, "Dam break", o);
    const std::string size =
        " -scale-to-x " + std::to_string(png.width) + " -scale-to-y " + std::to_string(png.height);
    const fs::path pdf = scratch("sheet.pdf"), svg = scratch("sheet.svg");
    writeFigure(pdf.string(), VectorFormat::Pdf, renderer(), p, st, "Dam break", o);
    writeFigure(svg.string(), VectorFormat::Svg, renderer(), p, st, "Dam break", o);
    media::writePng(scratch("sheet.png").string(), png, o.dpi);
    {
        std::ifstream in(pdf, std::ios::binary);
        std::string head(8, '\0');
        in.read(head.data(), 8);
        EXPECT_EQ(head.substr(0, 5), "%PDF-");
    }
    // The same sheet written again a second later is the same file (no creation time in it).
    {
        const fs::path again = scratch("sheet_again.pdf");
        std::this_thread::sleep_for(std::chrono::milliseconds(1100));
        writeFigure(again.string(), VectorFormat::Pdf, renderer(), p, st, "Dam break", o);
        const auto bytes = [](const fs::path& f) {
            std::ifstream in(f, std::ios::binary);
            return std::string((std::istreambuf_iterator<char>(in)), {});
        };
        EXPECT_EQ(bytes(pdf), bytes(again)) << "figure.pdf differs between two writes";
    }
    // SVG structure: a page of width_px * 72 / dpi points, glyphs, circles for particles.
    std::ifstream sin(svg);
    const std::string svg_text((std::istreambuf_iterator<char>(sin)), {});
    char width_attr[64];
    std::snprintf(width_attr, sizeof width_attr, "width=\"%gpt\"", png.width * 72.0 / o.dpi);
    EXPECT_NE(svg_text.find(width_attr), std::string::npos) << width_attr;
    EXPECT_NE(svg_text.find("<image"), std::string::npos); // the colour bar's gradient
    EXPECT_NE(svg_text.find("glyph"), std::string::npos);

#ifdef SPH_PDFTOPPM
    const fs::path out = scratch("sheet_pdf");
    ASSERT_EQ(run(std::string(SPH_PDFTOPPM) + " -png -singlefile" + size + " " + pdf.string() +
                  " " + out.string()),
              0);
    const Image from_pdf = media::readPng(out.string() + ".png");
    const auto r = media::compareImages(png, media::onWhite(from_pdf));
    std::printf("PDF vs PNG: metric %.3g (%d px of %d x %d)\n", r.metric, r.differing_pixels,
                png.width, png.height);
    EXPECT_LE(r.metric, 1e-3) << r.differing_pixels << " px";
    media::writePng(scratch("sheet_pdf_diff.png").string(),
                    media::diffImage(png, media::onWhite(from_pdf)));
#else
    GTEST_LOG_(INFO) << "pdftoppm not found (Debian poppler-utils): PDF not rasterised";
#endif
#ifdef SPH_PDFTOTEXT
    const fs::path txt = scratch("sheet.txt");
    ASSERT_EQ(run(std::string(SPH_PDFTOTEXT) + " " + pdf.string() + " " + txt.string()), 0);
    std::ifstream tin(txt);
    const std::string text((std::istreambuf_iterator<char>(tin)), {});
    for (const char* s : {"Dam break", "(a)", "(c)", "t = 0.00 s", "t = 0.20 s", "x (m)", "y (m)",
                          "p (kPa)", "1.5"}) {
        EXPECT_NE(text.find(s), std::string::npos) << "PDF text lacks \"" << s << "\"";
    }
#endif
#ifdef SPH_RSVG_CONVERT
    const fs::path sout = scratch("sheet_svg.png");
    ASSERT_EQ(run(std::string(SPH_RSVG_CONVERT) + " -b white -w " + std::to_string(png.width) +
                  " -h " + std::to_string(png.height) + " " + svg.string() + " -o " +
                  sout.string()),
              0);
    const auto rs = media::compareImages(png, media::onWhite(media::readPng(sout.string())));
    std::printf("SVG vs PNG: metric %.3g (%d px)\n", rs.metric, rs.differing_pixels);
    EXPECT_LE(rs.metric, 1e-3) << rs.differing_pixels << " px";
#else
    GTEST_LOG_(INFO) << "rsvg-convert not found (Debian librsvg2-bin): SVG checked for structure";
#endif
}

// Field mode: the vector sheet embeds each panel's field image.
TEST(Figure, FieldModeEmbedsTheFieldImage) {
    const auto p = panels(2);
    RenderSettings st = settings();
    st.mode = sph::RenderMode::Field;
    FigureOptions o;
    o.columns = 2;
    const fs::path svg = scratch("field.svg");
    writeFigure(svg.string(), VectorFormat::Svg, renderer(), p, st, "", o);
    std::ifstream sin(svg);
    const std::string text((std::istreambuf_iterator<char>(sin)), {});
    std::size_t images = 0;
    for (std::size_t at = text.find("<image"); at != std::string::npos;
         at = text.find("<image", at + 1)) {
        ++images;
    }
    EXPECT_GE(images, 3u); // two panels and the colour bar
#ifdef SPH_RSVG_CONVERT
    const Image png = composeFigure(renderer(), p, st, "", o);
    const fs::path sout = scratch("field_svg.png");
    ASSERT_EQ(run(std::string(SPH_RSVG_CONVERT) + " -b white -w " + std::to_string(png.width) +
                  " -h " + std::to_string(png.height) + " " + svg.string() + " -o " +
                  sout.string()),
              0);
    EXPECT_LE(media::compareImages(png, media::onWhite(media::readPng(sout.string()))).metric,
              1e-3);
#endif
}

TEST(Figure, RejectsBadOptions) {
    FigureOptions o;
    EXPECT_THROW(figureLayout({}, settings(), "", o), InputError);
    o.columns = 0;
    EXPECT_THROW(figureLayout(panels(1), settings(), "", o), InputError);
    o.columns = 3;
    o.width_px = 300; // 3 panels do not fit
    EXPECT_THROW(figureLayout(panels(3), settings(), "", o), InputError);
    o = {};
    EXPECT_THROW(writeFigure("/nonexistent-dir/x.pdf", VectorFormat::Pdf, renderer(), panels(1),
                             settings(), "", o),
                 IoError);
}

// Movie frames: "0.25x" after the time label when playback is set (fps * frame_interval).
TEST(Renderer, PlaybackSpeedFollowsTheTimeLabel) {
    EXPECT_EQ(playbackLabel(25 * 0.01), "0.25x");
    EXPECT_EQ(playbackLabel(30 * 0.02), "0.6x");
    EXPECT_EQ(playbackLabel(25 * 0.04), "1x");
    Renderer r(640, 360);
    const Snapshot s = synth::makeDamBreak(0.02);
    RenderSettings st = settings();
    st.colorbar = false;
    const FrameLayout L = r.layout(s, st);
    const Image without = r.draw(s, st);
    st.playback = 0.25;
    const Image with = r.draw(s, st);
    // The extra ink is in the label line, right of the time label, left of the domain's middle.
    Image scratch_img(1, 1, 3);
    Canvas m(scratch_img);
    const int label_end = L.domain.x0 + static_cast<int>(m.textWidth(timeLabel(s.time), L.font_px));
    m.finish();
    int extra = 0, elsewhere = 0;
    for (int y = 0; y < with.height; ++y) {
        for (int x = 0; x < with.width; ++x) {
            const bool differs = std::memcmp(with.at(x, y), without.at(x, y), 3) != 0;
            const bool in_label = y < L.domain.y0 && x > label_end;
            (in_label ? extra : elsewhere) += differs;
        }
    }
    EXPECT_GT(extra, 30);
    EXPECT_EQ(elsewhere, 0);
}

namespace {

// Room for captions only where a row has them: a comparison's sheet captions its runs once, over
// the first row, and the rows below start as close as the label line alone needs.
TEST(Figure, CaptionsTakeRoomOnlyInTheirRows) {
    const auto p = panels(4);
    FigureOptions o;
    o.columns = 2;
    const std::vector<PanelCaption> three{{"run a"}, {"time.cfl = 0.2"}, {"2.0 s wall"}};
    const FigureLayout bare = figureLayout(p, settings(), "", o);
    o.captions = {three, three, three, three};
    const FigureLayout every = figureLayout(p, settings(), "", o);
    o.captions = {three, three};
    const FigureLayout first = figureLayout(p, settings(), "", o);
    const int band = every.boxes[0].y0 - bare.boxes[0].y0; // three lines of captions
    EXPECT_GT(band, 2 * bare.label_px);
    // The first row as with captions everywhere, the second moved up by one band.
    EXPECT_EQ(first.boxes[0].y0, every.boxes[0].y0);
    EXPECT_EQ(first.boxes[1].y0, every.boxes[1].y0);
    EXPECT_EQ(first.boxes[2].y0, every.boxes[2].y0 - band);
    EXPECT_EQ(first.boxes[3].y0, first.boxes[2].y0);
    EXPECT_EQ(first.height, every.height - band);
    // The colour bar spans the boxes as it does on every sheet.
    EXPECT_EQ(first.colorbar.y1 - first.colorbar.y0, every.colorbar.y1 - every.colorbar.y0 - band);
}

} // namespace
