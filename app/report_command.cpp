// `sphmovie report`: a run's or a sweep's files as one static page. Reads run.json, the sweep's
// plan and its runs (run/), places the run's pictures beside the page (a hard link, or a copy
// across file systems) and has the Python package draw the metrics plots; no simulation, no
// drawing of particles.
#include "report_command.hpp"

#include "cli_common.hpp"
#include "html.hpp"
#include "run_lock.hpp"
#include "sph/atomic_file.hpp"
#include "sph/error.hpp"
#include "sph/run/compare.hpp"
#include "sph/run/run_directory.hpp"
#include "sph/run/sweep.hpp"
#include "subprocess.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fmt/format.h>
#include <map>
#include <optional>
#include <thread>

namespace sph::app {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;
using Clock = std::chrono::steady_clock;

constexpr const char* kStyle =
    R"(body { font: 15px/1.45 "DejaVu Sans", sans-serif; margin: 1.5em auto; max-width: 72em; padding: 0 1em; color: #1a1a1a; }
h1 { font-size: 1.5em; margin-bottom: 0.2em; }
h2 { font-size: 1.2em; margin-top: 1.6em; border-bottom: 1px solid #ccc; }
table { border-collapse: collapse; margin: 0.5em 0; }
th, td { border: 1px solid #ccc; padding: 0.2em 0.6em; text-align: left; vertical-align: top; }
td.n { text-align: right; font-variant-numeric: tabular-nums; }
th { background: #f0f0f0; }
table.sortable th { cursor: pointer; }
.wide { overflow-x: auto; }
code { font-family: "DejaVu Sans Mono", monospace; font-size: 0.92em; }
.status { padding: 0.5em 0.8em; border-radius: 4px; font-weight: bold; }
.ok { background: #e6f4e6; color: #14591a; }
.bad { background: #fde8e8; color: #b00000; border: 2px solid #b00000; }
img, video { max-width: 100%; height: auto; border: 1px solid #ddd; }
.muted { color: #666; }
svg a circle { cursor: pointer; }
)";

void placeAsset(const fs::path& src, const fs::path& dst) {
    std::error_code ec;
    fs::remove(dst, ec);
    fs::create_hard_link(src, dst, ec);
    if (ec)
        fs::copy_file(src, dst, fs::copy_options::overwrite_existing);
}

/// DIR/report, created; an existing one is used only when it is empty or holds a page this
/// command wrote (its generator tag), so nothing of the user's is replaced.
fs::path prepareReportDir(const fs::path& dir) {
    const fs::path report = dir / "report";
    if (fs::exists(report)) {
        if (!fs::is_directory(report))
            throw InputError(fmt::format("{} exists and is not a directory: move it away (the "
                                         "report is written there)",
                                         report.string()));
        const fs::path index = report / "index.html";
        const bool ours = fs::is_regular_file(index) &&
                          run::readTextFile(index).find(kHtmlGenerator) != std::string::npos;
        if (!ours && !fs::is_empty(report))
            throw InputError(fmt::format("{} holds files that `sphmovie report` did not write: "
                                         "move them away (nothing in it is replaced)",
                                         report.string()));
    }
    fs::create_directories(report);
    return report;
}

std::string num(double v) {
    return std::isfinite(v) ? fmt::format("{:.4g}", v) : "n/a";
}

double numberOr(const json& j, const char* key, double fallback = NAN) {
    return j.contains(key) && j[key].is_number() ? j[key].get<double>() : fallback;
}

std::string row(std::initializer_list<std::string> cells) {
    std::string r = "<tr>";
    for (const auto& c : cells)
        r += c;
    return r + "</tr>\n";
}
std::string td(const std::string& text) {
    return "<td>" + htmlEscape(text) + "</td>";
}
std::string tdn(const std::string& text) {
    return "<td class=\"n\">" + htmlEscape(text) + "</td>";
}
std::string tdHtml(const std::string& html) {
    return "<td>" + html + "</td>";
}

/// The status line: green for a completed run; red, with the reason, for anything else.
std::string statusBlock(const json& j, const fs::path& dir) {
    const std::string status = j.value("status", "");
    const double t = numberOr(j, "t_end");
    if (status == "completed")
        return fmt::format("<p class=\"status ok\">Completed: t = {} s in {} steps.</p>\n", num(t),
                           j.value("steps", 0L));
    std::string why;
    if (status == "interrupted")
        why = fmt::format("Interrupted at t = {} s by {}: everything below stops there. Continue "
                          "it with <code>sphmovie run --resume {}</code>.",
                          num(t), htmlEscape(j.value("interrupted_by", "a signal")),
                          htmlEscape(dir.string()));
    else if (status == "unstable")
        why = fmt::format("Unstable at t = {} s: {}", num(t), htmlEscape(j.value("error", "")));
    else if (status == "failed")
        why = fmt::format("Failed: {}", htmlEscape(j.value("error", "(no reason recorded)")));
    else if (status == "running")
        why = "Not finished: run.json says the run is still running, or it was killed before it "
              "could say otherwise.";
    else
        why = fmt::format("Status '{}' {}", htmlEscape(status), htmlEscape(j.value("error", "")));
    return fmt::format("<p class=\"status bad\">{}</p>\n", why);
}

std::string errorTable(const json& j) {
    const json errors = j.value("errors", json::object());
    if (errors.empty())
        return "<p class=\"muted\">This case has no reference to measure errors against.</p>\n";
    const json meanings = j.value("error_meanings", json::object());
    std::string h = "<table>\n<tr><th>metric</th><th>value</th><th>meaning</th></tr>\n";
    for (const auto& [name, v] : errors.items())
        h += row(
            {tdHtml("<code>" + htmlEscape(name) + "</code>"),
             tdn(v.is_number() ? num(v.get<double>()) : "n/a"),
             td(meanings.value(name, v.is_number() ? "" : "the run does not cover its window"))});
    h += "</table>\n";
    const json ref = j.value("reference", json::object());
    if (!ref.empty()) {
        h += "<p>Reference values: ";
        bool first = true;
        for (const auto& [name, v] : ref.items()) {
            h += fmt::format("{}<code>{}</code> = {}", first ? "" : ", ", htmlEscape(name),
                             v.is_number() ? num(v.get<double>()) : htmlEscape(v.dump()));
            first = false;
        }
        h += "</p>\n";
    }
    return h;
}

/// Seconds per part, largest first, with its share of `total`.
std::string secondsTable(const json& parts, double total, const char* what) {
    std::vector<std::pair<std::string, double>> v;
    for (const auto& [k, x] : parts.items())
        if (x.is_number())
            v.emplace_back(k, x.get<double>());
    std::stable_sort(v.begin(), v.end(), [](auto& a, auto& b) { return a.second > b.second; });
    std::string h = fmt::format("<table>\n<tr><th>{}</th><th>seconds</th><th>of the wall "
                                "time</th></tr>\n",
                                what);
    for (const auto& [k, x] : v)
        h += row({tdHtml("<code>" + htmlEscape(k) + "</code>"), tdn(fmt::format("{:.3f}", x)),
                  tdn(total > 0 ? fmt::format("{:.1f} %", 100 * x / total) : "")});
    return h + "</table>\n";
}

std::string costSection(const json& j) {
    const double wall = numberOr(j, "wall_s");
    const long steps = j.value("steps", 0L);
    const long fluid = j.value("n_fluid", 0L);
    std::string h = "<table>\n";
    h += row({td("wall time"), tdn(std::isfinite(wall) ? fmt::format("{:.2f} s", wall) : "n/a")});
    h += row({td("steps"), tdn(std::to_string(steps))});
    h += row({td("fluid / boundary particles"),
              tdn(fmt::format("{} / {}", fluid, j.value("n_boundary", 0L)))});
    h += row({td("threads"), tdn(std::to_string(j.value("threads", 0)))});
    if (wall > 0)
        h += row({td("particle steps per second"),
                  tdn(fmt::format("{:.3g}", double(steps) * double(fluid) / wall))});
    if (j.contains("media_fraction") && j["media_fraction"].is_number())
        h += row({td("media share of the wall time"),
                  tdn(fmt::format("{:.0f} %", 100 * j["media_fraction"].get<double>()))});
    h += "</table>\n";
    if (j.contains("solver_seconds"))
        h += "<h3>Solver phases</h3>\n" + secondsTable(j["solver_seconds"], wall, "phase");
    if (j.contains("media_seconds"))
        h += "<h3>Media stages</h3>\n" + secondsTable(j["media_seconds"], wall, "stage");
    return h;
}

std::string settingsSection(const json& j) {
    std::string h;
    const auto overrides = j.value("overrides", std::vector<std::string>{});
    const std::string quality = j.value("quality", "");
    h += fmt::format(
        "<p>Case file <code>{}</code>{}{}.</p>\n", htmlEscape(j.value("case_file", "")),
        quality.empty() ? "" : ", preset <code>" + htmlEscape(quality) + "</code>",
        overrides.empty() ? std::string(", no --set") : ", --set " + [&] {
            std::string s;
            for (const auto& o : overrides)
                s += (s.empty() ? "" : " ") + std::string("<code>") + htmlEscape(o) + "</code>";
            return s;
        }());
    h += "<table>\n<tr><th>key</th><th>value</th></tr>\n";
    for (const auto& [k, v] : run::flattenSettings(j.value("settings", json::object())))
        h += row({tdHtml("<code>" + htmlEscape(k) + "</code>"), td(v)});
    return h + "</table>\n";
}

std::string provenanceSection(const json& j) {
    std::string h = "<table>\n";
    for (const char* k : {"version", "case_file", "case_sha256", "quality", "render_backend",
                          "render_context", "video_codec", "threads"}) {
        if (!j.contains(k))
            continue;
        const json& v = j[k];
        h += row({tdHtml("<code>" + std::string(k) + "</code>"),
                  td(v.is_string() ? v.get<std::string>() : v.dump())});
    }
    h += "</table>\n";
    const auto notes = j.value("notes", std::vector<std::string>{});
    if (!notes.empty()) {
        h += "<p>The loader's notes:</p>\n<ul>\n";
        for (const auto& n : notes)
            h += "<li>" + htmlEscape(n) + "</li>\n";
        h += "</ul>\n";
    }
    return h;
}

/// Whether `plot` was written after every file it is drawn from.
bool newerThan(const fs::path& plot, std::initializer_list<fs::path> sources) {
    std::error_code ec;
    const auto t = fs::last_write_time(plot, ec);
    if (ec)
        return false;
    for (const auto& s : sources) {
        const auto ts = fs::last_write_time(s, ec);
        if (ec || ts > t)
            return false;
    }
    return true;
}

/// A run's page in `report` (prepareReportDir). `plotted`: report/metrics.png was made by the
/// caller (a sweep draws all its runs' plots in one Python process); otherwise it is taken from the
/// run's own metrics.png when that is newer than metrics.csv and run.json, or drawn now.
void writeRunPage(const fs::path& dir, const fs::path& report, const json& j,
                  std::optional<bool> plotted, const std::string& up_link) {
    const run::RunFiles rf{dir};
    std::string body;
    const std::string name = dir.lexically_normal().filename().empty()
                                 ? dir.lexically_normal().parent_path().filename().string()
                                 : dir.lexically_normal().filename().string();
    const std::string title = j.value("settings", json::object())
                                  .value("case", json::object())
                                  .value("title", j.value("name", "run"));
    if (!up_link.empty())
        body += fmt::format("<p><a href=\"{}\">&larr; the sweep</a></p>\n", up_link);
    body += fmt::format("<h1>{}</h1>\n<p class=\"muted\">Run <code>{}</code>, case "
                        "<code>{}</code></p>\n",
                        htmlEscape(title), htmlEscape(name), htmlEscape(j.value("name", "")));
    body += statusBlock(j, dir);

    body += "<h2>Movie</h2>\n";
    if (fs::is_regular_file(rf.movie())) {
        placeAsset(rf.movie(), report / "movie.mp4");
        body += "<video id=\"movie\" controls preload=\"auto\" src=\"movie.mp4\"></video>\n";
    } else {
        body += "<p class=\"muted\">No movie.mp4 (output.movie is off, or the run made none "
                "yet).</p>\n";
    }
    body += "<h2>Figure</h2>\n";
    bool any_figure = false;
    for (const FigureFormat f : {FigureFormat::Png, FigureFormat::Pdf, FigureFormat::Svg}) {
        const fs::path src = rf.figure(f);
        if (!fs::is_regular_file(src))
            continue;
        placeAsset(src, report / src.filename());
        if (f == FigureFormat::Png)
            body += "<p><img src=\"figure.png\" alt=\"figure sheet\"></p>\n";
        else
            body += fmt::format("<p><a href=\"{0}\">{0}</a></p>\n", src.filename().string());
        any_figure = true;
    }
    if (!any_figure)
        body += "<p class=\"muted\">No figure sheet (output.figure is off, or the run did not "
                "finish).</p>\n";

    body += "<h2>Metrics against the references</h2>\n";
    const fs::path plot = report / "metrics.png";
    bool have_plot = false;
    if (plotted) {
        have_plot = *plotted && newerThan(plot, {rf.metricsCsv(), rf.runJson()});
    } else if (fs::is_regular_file(rf.metricsCsv())) {
        if (newerThan(rf.plot(false, "png"), {rf.metricsCsv(), rf.runJson()})) {
            placeAsset(rf.plot(false, "png"), plot);
            have_plot = true;
        } else {
            have_plot = runPlot(
                {"run", "-q", dir.string(), "--data", SPH_DATA_DIR, "--out", plot.string()});
        }
    }
    body += have_plot ? "<p><img src=\"metrics.png\" alt=\"metrics against the references\"></p>\n"
                      : "<p class=\"muted\">No metrics plot (no metrics.csv, or no Python with "
                        "matplotlib: see the message printed by <code>sphmovie "
                        "report</code>).</p>\n";
    body += "<h2>Errors</h2>\n" + errorTable(j);
    body += "<h2>Cost</h2>\n" + costSection(j);
    body += "<h2>Effective settings</h2>\n" + settingsSection(j);
    body += "<h2>Provenance</h2>\n" + provenanceSection(j);
    writeFileAtomic(report / "index.html", htmlPage(title + " - " + name, kStyle, body));
}

json requireRunJson(const fs::path& dir) {
    run::requireRunDirectory(dir);
    const auto j = run::readRunJson(dir);
    if (!j)
        throw InputError(fmt::format("{} has no run.json: the run has not started (or its "
                                     "directory is damaged); run it with `sphmovie run`",
                                     dir.string()));
    return *j;
}

// ---- sweeps

/// The metrics plots of `plots` (run directory, PNG), shared among up to one Python process per
/// core (at most 4, and one for fewer than 4 plots): each process pays Python's start and
/// matplotlib's import once for its share. A failure is reported on stderr; the pages then say
/// there is no plot.
void plotRuns(const std::vector<std::pair<fs::path, fs::path>>& plots) {
    if (plots.empty())
        return;
    const PythonCommand py = pythonCommand();
    const std::vector<std::string> head = {"runs", "-q", "--data", SPH_DATA_DIR};
    if (py.interpreter.empty()) { // runPlot says why there is no plot
        runPlot(head);
        return;
    }
    const std::size_t cores = std::max(1u, std::thread::hardware_concurrency());
    const std::size_t jobs = plots.size() < 4 ? 1 : std::min<std::size_t>({cores, 4, plots.size()});
    std::vector<pid_t> started;
    for (std::size_t k = 0; k < jobs; ++k) {
        std::vector<std::string> cmd = {py.interpreter, "-m", "sphmovie.plot"};
        cmd.insert(cmd.end(), head.begin(), head.end());
        for (std::size_t i = k; i < plots.size(); i += jobs) {
            cmd.push_back(plots[i].first.string());
            cmd.push_back(plots[i].second.string());
        }
        try {
            started.push_back(spawn(cmd, {}, py.env));
        } catch (const IoError& e) {
            std::fprintf(stderr, "sphmovie: warning: %s; some metrics plots not made\n", e.what());
        }
    }
    for (std::size_t k = 0; k < started.size(); ++k) {
        int rc = 0;
        waitAny(rc);
        if (rc != 0)
            std::fprintf(stderr,
                         "sphmovie: warning: the plot script failed (%s -m sphmovie.plot runs, "
                         "exit %d); the pages say which runs have no plot\n",
                         py.interpreter.c_str(), rc);
    }
}

/// The Pareto plot as inline SVG: wall time (log scale) against |error|, each point a link to
/// its run's page; the front (no run cheaper and more accurate) filled.
std::string paretoSvg(const std::vector<run::SweepRow>& rows, const std::string& column) {
    struct P {
        double x, y;
        const run::SweepRow* r;
    };
    std::vector<P> pts;
    for (const auto& r : rows) {
        const auto it = r.errors.find(column);
        if (it != r.errors.end() && it->second && r.wall_s > 0 && std::isfinite(*it->second))
            pts.push_back({r.wall_s, std::abs(*it->second), &r});
    }
    if (pts.empty())
        return "<p class=\"muted\">No run has both a wall time and this error.</p>\n";
    std::vector<bool> front(pts.size(), true);
    for (std::size_t i = 0; i < pts.size(); ++i)
        for (std::size_t k = 0; k < pts.size(); ++k)
            if (k != i && pts[k].x <= pts[i].x && pts[k].y <= pts[i].y &&
                (pts[k].x < pts[i].x || pts[k].y < pts[i].y))
                front[i] = false;
    const double W = 720, H = 420, L = 80, R = 20, T = 20, B = 60;
    double x0 = INFINITY, x1 = -INFINITY, y1 = 0;
    for (const auto& p : pts) {
        x0 = std::min(x0, p.x);
        x1 = std::max(x1, p.x);
        y1 = std::max(y1, p.y);
    }
    const double lx0 = std::log10(x0) - 0.1, lx1 = std::log10(x1) + 0.1;
    y1 = y1 > 0 ? y1 * 1.1 : 1;
    auto X = [&](double x) { return L + (std::log10(x) - lx0) / (lx1 - lx0) * (W - L - R); };
    auto Y = [&](double y) { return H - B - y / y1 * (H - T - B); };
    std::string s = fmt::format("<svg id=\"pareto\" xmlns=\"http://www.w3.org/2000/svg\" "
                                "width=\"{}\" height=\"{}\" viewBox=\"0 0 {} {}\" "
                                "font-family=\"DejaVu Sans, sans-serif\" font-size=\"12\">\n",
                                W, H, W, H);
    s += fmt::format("<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"none\" "
                     "stroke=\"#444\"/>\n",
                     L, T, W - L - R, H - T - B);
    // Ticks: decades and their 2 and 5 on x (or, within less than that, the runs' extremes),
    // five steps on y.
    std::vector<double> xticks;
    for (int e = int(std::floor(lx0)); e <= int(std::ceil(lx1)); ++e)
        for (const double m : {1.0, 2.0, 5.0}) {
            const double x = m * std::pow(10.0, e);
            if (std::log10(x) >= lx0 && std::log10(x) <= lx1)
                xticks.push_back(x);
        }
    if (xticks.size() < 2) // the extremes, or one of them when their labels would overlap
        xticks = X(x1) - X(x0) < 60 ? std::vector<double>{x0} : std::vector<double>{x0, x1};
    for (const double x : xticks)
        s += fmt::format("<line x1=\"{0:.1f}\" x2=\"{0:.1f}\" y1=\"{1}\" y2=\"{2}\" "
                         "stroke=\"#444\"/><text x=\"{0:.1f}\" y=\"{3}\" "
                         "text-anchor=\"middle\">{4:.3g}</text>\n",
                         X(x), H - B, H - B + 5, H - B + 18, x);
    for (int k = 0; k <= 5; ++k) {
        const double y = y1 * k / 5;
        s += fmt::format("<line x1=\"{0}\" x2=\"{1}\" y1=\"{2:.1f}\" y2=\"{2:.1f}\" "
                         "stroke=\"#444\"/><text x=\"{3}\" y=\"{4:.1f}\" "
                         "text-anchor=\"end\">{5:.3g}</text>\n",
                         L - 5, L, Y(y), L - 8, Y(y) + 4, y);
    }
    s += fmt::format("<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">wall time (s, log "
                     "scale)</text>\n",
                     (L + W - R) / 2, H - 15);
    s += fmt::format("<text transform=\"translate(18 {}) rotate(-90)\" "
                     "text-anchor=\"middle\">|{}|</text>\n",
                     (T + H - B) / 2, htmlEscape(column));
    for (std::size_t i = 0; i < pts.size(); ++i) {
        const auto& p = pts[i];
        std::string label = p.r->run;
        for (const auto& [k, v] : p.r->values)
            label += fmt::format(", {} = {}", k, v);
        s += fmt::format("<a href=\"{}\"><circle cx=\"{:.1f}\" cy=\"{:.1f}\" r=\"6\" "
                         "fill=\"{}\" stroke=\"#1f4e9c\" stroke-width=\"1.5\"><title>{}: {:.3g} "
                         "s, {} {:.4g}</title></circle></a>\n",
                         htmlEscape(urlPath("../" + p.r->dir + "/report/index.html")), X(p.x),
                         Y(p.y), front[i] ? "#1f4e9c" : "white", htmlEscape(label), p.x,
                         htmlEscape(column), p.y);
    }
    s += "</svg>\n<p class=\"muted\">Filled: the Pareto front (no other run is both cheaper and "
         "more accurate). Each point opens its run's page.</p>\n";
    return s;
}

constexpr const char* kSortScript = R"(<script>
for (const table of document.querySelectorAll("table.sortable")) {
  table.querySelectorAll("th").forEach((th, i) => th.addEventListener("click", () => {
    const body = table.tBodies[0], rows = Array.from(body.rows);
    const up = th.dataset.dir !== "up";
    th.dataset.dir = up ? "up" : "down";
    const key = r => r.cells[i].dataset.v !== undefined ? r.cells[i].dataset.v : r.cells[i].textContent;
    rows.sort((a, b) => {
      const x = key(a), y = key(b), nx = parseFloat(x), ny = parseFloat(y);
      const c = !isNaN(nx) && !isNaN(ny) ? nx - ny : x.localeCompare(y);
      return up ? c : -c;
    });
    for (const r of rows) body.appendChild(r);
  }));
}
</script>
)";

int sweepReport(const fs::path& dir, bool quiet, Clock::time_point t0) {
    const run::SweepPlan plan = run::readPlan(dir);
    // The sweep's own lock: a sweep still running there (or another report) is refused.
    const DirectoryLock lock(dir, "write a report");
    const run::SweepResult res = run::collect(dir, plan);
    const fs::path report = prepareReportDir(dir);

    // Every run with a run.json gets its page. Their metrics plots (those not newer than the
    // run's metrics.csv and run.json already) are drawn by a few Python processes at once.
    std::vector<std::pair<fs::path, json>> pages;
    std::vector<std::pair<fs::path, fs::path>> plots;
    for (const auto& r : res.rows) {
        const fs::path rd = dir / r.dir;
        const auto j = run::readRunJson(rd);
        const run::RunFiles rf{rd};
        if (!j || !fs::is_regular_file(rf.caseToml()))
            continue;
        prepareReportDir(rd);
        pages.emplace_back(rd, *j);
        const fs::path plot = rd / "report" / "metrics.png";
        if (fs::is_regular_file(rf.metricsCsv()) &&
            !newerThan(plot, {rf.metricsCsv(), rf.runJson()}))
            plots.emplace_back(rd, plot);
    }
    plotRuns(plots);
    for (const auto& [rd, j] : pages)
        writeRunPage(rd, rd / "report", j, true, "../../../report/index.html");

    std::string body = fmt::format("<h1>Sweep of <code>{}</code></h1>\n",
                                   htmlEscape(plan.case_file.filename().string()));
    std::string varied;
    for (const auto& v : plan.vary) {
        std::string vals;
        for (const auto& x : v.values)
            vals += (vals.empty() ? "" : ", ") + x;
        varied += fmt::format("{}<code>{}</code> = {}", varied.empty() ? "" : "; ",
                              htmlEscape(v.key), htmlEscape(vals));
    }
    int finished = 0;
    for (const auto& r : res.rows)
        finished += r.status == "completed" || r.status == "unstable";
    body += fmt::format("<p>{} runs ({} finished), varying {}{}.</p>\n", res.rows.size(), finished,
                        varied, plan.zip ? " (paired)" : "");
    if (finished < int(res.rows.size()))
        body += fmt::format("<p class=\"status bad\">{} of {} runs did not finish: see their "
                            "status below.</p>\n",
                            res.rows.size() - std::size_t(finished), res.rows.size());

    // The Pareto plot's error: the first column (the case's main error) that any run has.
    std::string main_error;
    for (const auto& c : res.error_columns) {
        for (const auto& r : res.rows) {
            const auto it = r.errors.find(c);
            if (main_error.empty() && it != r.errors.end() && it->second &&
                std::isfinite(*it->second))
                main_error = c;
        }
    }
    body += "<h2>Cost against accuracy</h2>\n";
    if (!main_error.empty())
        body += paretoSvg(res.rows, main_error);
    if (fs::is_regular_file(dir / "sweep.png")) {
        placeAsset(dir / "sweep.png", report / "sweep.png");
        body += "<p><img src=\"sweep.png\" alt=\"every error against wall time\"></p>\n";
    }

    body += "<h2>The runs side by side</h2>\n";
    const fs::path montage = dir / "montage";
    if (fs::is_regular_file(montage / "movie.mp4")) {
        placeAsset(montage / "movie.mp4", report / "montage.mp4");
        body += "<video id=\"montage\" controls preload=\"auto\" src=\"montage.mp4\"></video>\n";
        if (fs::is_regular_file(montage / "figure.png")) {
            placeAsset(montage / "figure.png", report / "montage.png");
            body += "<p><img src=\"montage.png\" alt=\"the runs side by side at the output "
                    "times\"></p>\n";
        }
    } else {
        body += fmt::format("<p class=\"muted\">No montage: make one with <code>sphmovie sweep "
                            "--collect {} --montage</code> (the runs need their movie frames' "
                            "snapshots: a sweep run with <code>--montage</code> keeps them), or "
                            "<code>sphmovie compare</code> a chosen few.</p>\n",
                            htmlEscape(dir.string()));
    }

    body += "<h2>Runs</h2>\n<p class=\"muted\">Click a column's heading to sort by it.</p>\n"
            "<div class=\"wide\"><table class=\"sortable\" "
            "id=\"runs\">\n<thead><tr><th>run</th><th>status</th>";
    std::vector<std::string> keys;
    for (const auto& v : plan.vary)
        keys.push_back(v.key);
    for (const auto& k : keys)
        body += "<th>" + htmlEscape(k) + "</th>";
    body += "<th>particles</th><th>steps</th><th>wall (s)</th>";
    for (const auto& c : res.error_columns)
        body += "<th>" + htmlEscape(c) + "</th>";
    body += "</tr></thead>\n<tbody>\n";
    for (const auto& r : res.rows) {
        const bool page = fs::is_regular_file(dir / r.dir / "report" / "index.html");
        std::string line = "<tr>";
        line += page ? tdHtml(fmt::format("<a href=\"{}\">{}</a>",
                                          htmlEscape(urlPath("../" + r.dir + "/report/index.html")),
                                          htmlEscape(r.run)))
                     : td(r.run);
        line +=
            r.status == "completed"
                ? td(r.status)
                : tdHtml("<span class=\"bad\">" + htmlEscape(r.status) +
                         (r.diagnosis.empty() ? "" : ": " + htmlEscape(r.diagnosis)) + "</span>");
        for (const auto& k : keys) {
            std::string v;
            for (const auto& [kk, vv] : r.values)
                if (kk == k)
                    v = vv;
            line += td(v);
        }
        line += tdn(std::to_string(r.particles)) + tdn(std::to_string(r.steps)) +
                tdn(fmt::format("{:.2f}", r.wall_s));
        for (const auto& c : res.error_columns) {
            const auto it = r.errors.find(c);
            line += it != r.errors.end() && it->second ? tdn(num(*it->second)) : tdn("");
        }
        body += line + "</tr>\n";
    }
    body += "</tbody>\n</table></div>\n";

    if (!res.convergence.empty()) {
        body += "<h2>Self-convergence in dx</h2>\n<p><code>err_self</code>: the RMS difference "
                "of each run's front measures to the finest run of its group (m).</p>\n"
                "<table>\n<tr><th>run</th><th>particles.dx</th><th>err_self (m)</th></tr>\n";
        for (const auto& r : res.rows) {
            std::string dx;
            for (const auto& [k, v] : r.values)
                if (k == "particles.dx")
                    dx = v;
            const auto it = r.errors.find("err_self");
            body += row({td(r.run), tdn(dx),
                         tdn(it != r.errors.end() && it->second ? num(*it->second) : "n/a")});
        }
        body += "</table>\n<ul>\n";
        for (const auto& c : res.convergence)
            body += "<li>" + htmlEscape(c) + "</li>\n";
        body += "</ul>\n";
    }
    body += kSortScript;
    writeFileAtomic(report / "index.html",
                    htmlPage("sweep of " + plan.case_file.filename().string(), kStyle, body));
    say(quiet, fmt::format("wrote {} ({} run pages) in {:.2f} s", (report / "index.html").string(),
                           pages.size(), std::chrono::duration<double>(Clock::now() - t0).count()));
    return 0;
}

} // namespace

int reportCommand(const ReportOptions& opt) {
    const auto t0 = Clock::now();
    if (fs::is_regular_file(opt.dir / "plan.json"))
        return sweepReport(opt.dir, opt.quiet, t0);
    if (!fs::is_directory(opt.dir))
        throw InputError(fmt::format("{}: no such directory (give a run directory or a sweep "
                                     "directory)",
                                     opt.dir.string()));
    if (!fs::exists(run::RunFiles{opt.dir}.caseToml()))
        throw InputError(fmt::format("{} is neither a run directory (no case.toml) nor a sweep "
                                     "directory (no plan.json)",
                                     opt.dir.string()));
    // The run's lock: a run, resume or render writing the directory (or another report) is
    // refused until it ends.
    const DirectoryLock lock(opt.dir, "write a report");
    const json j = requireRunJson(opt.dir);
    writeRunPage(opt.dir, prepareReportDir(opt.dir), j, std::nullopt, "");
    const fs::path index = opt.dir / "report" / "index.html";
    say(opt.quiet, fmt::format("wrote {} in {:.2f} s", index.string(),
                               std::chrono::duration<double>(Clock::now() - t0).count()));
    if (j.value("status", "") != "completed")
        std::fprintf(stderr, "sphmovie: note: the run's status is '%s': the page says so\n",
                     j.value("status", "").c_str());
    return 0;
}

} // namespace sph::app
