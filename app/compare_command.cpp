// `sphmovie compare`: finished runs side by side from their stored snapshots. run/ says which
// snapshot each run shows at a time and what differs between the runs; render/ lays the panels
// out on one sheet (one scale, one colour range); media/ writes the PNGs and the movie.
#include "compare_command.hpp"

#include "cli_common.hpp"
#include "process_tuning.hpp"
#include "run_lock.hpp"
#include "sph/atomic_file.hpp"
#include "sph/error.hpp"
#include "sph/media/png.hpp"
#include "sph/media/video.hpp"
#include "sph/render/figure.hpp"
#include "sph/run/compare.hpp"
#include "sph/run/errors.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <fmt/format.h>
#include <map>
#include <memory>
#include <set>

namespace sph::app {
namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

std::string runName(const std::filesystem::path& dir) {
    const std::filesystem::path p = dir.lexically_normal();
    const std::string name = p.filename().string();
    return name.empty() ? p.parent_path().filename().string() : name;
}

/// A run as the panels show it.
struct Panelled {
    run::FinishedRun run;
    Scene scene;
    SmoothingKernel kernel;
    std::vector<double> times;
    std::vector<std::string> labels; ///< caption lines but the alert line
};

/// "err_front_rms 0.12": the first error metric of the run's case (errors.hpp lists the
/// kind's metrics main one first), its value from run.json.
std::string mainError(const Panelled& p) {
    const auto rows = run::readMetricsRows(p.run.dir);
    const auto metrics = run::errorMetrics(p.scene, p.scene.particles, rows);
    if (metrics.empty())
        return "no reference";
    const std::string& name = metrics.front().name;
    const auto& errors = p.run.record.value("errors", nlohmann::json::object());
    double v = metrics.front().value;
    if (errors.contains(name) && errors[name].is_number())
        v = errors[name].get<double>();
    return std::isfinite(v) ? fmt::format("{} {:.3g}", name, v) : name + " n/a";
}

/// The output directory must not be one of the runs or any other run (its movie and figure
/// would be overwritten).
void checkOutputDirectory(const std::filesystem::path& out,
                          const std::vector<std::filesystem::path>& runs) {
    namespace fs = std::filesystem;
    std::error_code ec;
    for (const auto& r : runs)
        if (fs::exists(out, ec) && fs::equivalent(out, r, ec))
            throw InputError(fmt::format("-o {} is one of the runs compared: its movie and "
                                         "figure would be replaced; choose another -o",
                                         out.string()));
    const run::RunFiles rf{out};
    if (fs::exists(rf.caseToml(), ec) || fs::exists(rf.runJson(), ec))
        throw InputError(fmt::format("-o {} holds a run (case.toml or run.json): its movie and "
                                     "figure would be replaced; choose another -o",
                                     out.string()));
}

/// The image padded with white to even width and height (yuv420p halves the chroma planes).
Image evenSized(const Image& img) {
    const int w = img.width + (img.width & 1), h = img.height + (img.height & 1);
    if (w == img.width && h == img.height)
        return img;
    Image out(w, h, 3, 255);
    for (int y = 0; y < img.height; ++y)
        std::memcpy(out.at(0, y), img.at(0, y), std::size_t(img.width) * 3);
    return out;
}

} // namespace

int compareCommand(const CompareOptions& opt) {
    const auto t_start = Clock::now();
    if (opt.runs.size() < 2)
        throw InputError(fmt::format("compare needs two or more run directories (got {}): "
                                     "sphmovie compare RUN RUN... -o OUT",
                                     opt.runs.size()));
    if (opt.out_dir.empty())
        throw InputError("compare: give the output directory with -o OUT");
    if (opt.columns < 0)
        throw InputError(fmt::format("--columns {}: must be at least 1", opt.columns));
    checkOutputDirectory(opt.out_dir, opt.runs);
    // Shared locks on the runs read (a run, resume or render writing one of them is refused
    // until it ends), held until the comparison is written.
    std::vector<std::unique_ptr<DirectoryLock>> read_locks;
    for (const auto& dir : opt.runs)
        if (std::filesystem::is_directory(dir))
            read_locks.push_back(std::make_unique<DirectoryLock>(dir, "compare runs", true));

    std::vector<Panelled> runs;
    std::vector<run::FinishedRun> finished;
    for (const auto& dir : opt.runs)
        finished.push_back(run::readFinishedRun(dir));
    const auto diffs = run::settingDifferences(finished, opt.keys_first);
    std::set<std::string> cases;
    double interval = INFINITY;
    for (std::size_t i = 0; i < finished.size(); ++i) {
        Panelled p{finished[i], loadScene(run::RunFiles{finished[i].dir}.caseToml()), {}, {}, {}};
        p.kernel = {p.scene.solver.physics.kernel, p.scene.solver.h()};
        for (const auto& e : p.run.index)
            p.times.push_back(e.t);
        if (!std::is_sorted(p.times.begin(), p.times.end()))
            throw IoError(fmt::format("{}: the snapshot times are not in order (a damaged index; "
                                      "run the case again)",
                                      run::RunFiles{p.run.dir}.index().string()));
        // A run that stored movie frames: its frame interval; else its snapshots' spacing.
        const bool frames = std::any_of(p.run.index.begin(), p.run.index.end(),
                                        [](const run::IndexEntry& e) { return e.frame; });
        if (frames && p.scene.output.frame_interval > 0)
            interval = std::min(interval, p.scene.output.frame_interval);
        for (std::size_t k = 1; !frames && k < p.times.size(); ++k)
            if (p.times[k] > p.times[k - 1])
                interval = std::min(interval, p.times[k] - p.times[k - 1]);
        cases.insert(p.scene.name);
        runs.push_back(std::move(p));
    }
    if (!std::isfinite(interval) || !(interval > 0)) // one snapshot each
        interval = 0.01;
    const double tol = run::sameTimeTolerance(interval);
    std::vector<std::vector<double>> times;
    for (const auto& p : runs)
        times.push_back(p.times);
    run::requireCommonSnapshot(times, opt.runs, tol);

    // Captions: the run and, for runs of different cases, its case; what differs; the cost and
    // the main error.
    const bool mixed = cases.size() > 1;
    for (std::size_t i = 0; i < runs.size(); ++i) {
        Panelled& p = runs[i];
        std::string head = runName(p.run.dir);
        if (mixed)
            head += " (case " + p.scene.name + ")";
        if (p.run.status != "completed")
            head += fmt::format(" [{}]", p.run.status);
        p.labels.push_back(head);
        std::vector<std::string> d;
        for (const auto& s : diffs[i])
            if (!mixed || !s.starts_with("case."))
                d.push_back(s);
        // A line per differing setting, the cause (--set, --quality) first; past three the
        // rest share the third line.
        if (d.empty())
            p.labels.push_back("same settings");
        for (std::size_t k = 0; k < d.size() && k < 2; ++k)
            p.labels.push_back(d[k]);
        if (d.size() == 3)
            p.labels.push_back(d[2]);
        if (d.size() > 3) {
            std::string rest = fmt::format("+{} more:", d.size() - 2);
            for (std::size_t k = 2; k < d.size(); ++k)
                rest += fmt::format(" {}", std::string_view(d[k]).substr(0, d[k].find(" = ")));
            p.labels.push_back(rest);
        }
        p.labels.push_back(fmt::format("{:.1f} s wall, {} particles",
                                       p.run.record.value("wall_s", 0.0),
                                       p.run.record.value("n_fluid", 0)));
        p.labels.push_back(mainError(p));
    }

    // One colour range over every run's (the first run's colour quantity and style).
    RenderSettings rs = runs.front().scene.render;
    for (const auto& p : runs)
        if (p.scene.render.color_by == rs.color_by) {
            rs.range_min = std::min(rs.range_min, p.scene.render.range_min);
            rs.range_max = std::max(rs.range_max, p.scene.render.range_max);
        }
    rs.gauges = false; // the runs' gauges may differ: markers would belong to one run only
    const OutputPlan& plan = runs.front().scene.output;
    const std::string title = mixed ? fmt::format("{} runs of {} cases", runs.size(), cases.size())
                                    : (runs.front().scene.title.empty() ? runs.front().scene.name
                                                                        : runs.front().scene.title);

    std::filesystem::create_directories(opt.out_dir);
    const DirectoryLock out_lock(opt.out_dir, "write a comparison");
    tuneForOutputs(plan, false);
    render::Renderer renderer(rs.width, rs.height, render::createHeadlessContext(rs.backend));

    // Snapshots are read once each, as the frames reach them.
    std::map<std::pair<std::size_t, int>, Snapshot> cache;
    auto snapshot = [&](std::size_t r, int k) -> const Snapshot& {
        const auto key = std::make_pair(r, k);
        auto it = cache.find(key);
        if (it == cache.end())
            it = cache
                     .emplace(key, run::readIndexedSnapshot(runs[r].run.dir,
                                                            runs[r].run.index[std::size_t(k)],
                                                            runs[r].kernel))
                     .first;
        return it->second;
    };
    auto forget = [&](const run::AlignedFrame& f) { // keep only what this frame showed
        for (auto it = cache.begin(); it != cache.end();)
            it = it->first.second < f.entry[it->first.first] ? cache.erase(it) : std::next(it);
    };
    // A panel's captions; a run without a snapshot at the frame's time shows its nearest
    // earlier one, "t = 0.28 s" then saying in red that there is none at 0.30 s.
    auto panelsOf = [&](const run::AlignedFrame& f, std::vector<Snapshot>& panels,
                        render::FigureOptions& fo) {
        for (std::size_t r = 0; r < runs.size(); ++r) {
            panels.push_back(snapshot(r, f.entry[r]));
            std::vector<render::PanelCaption> c;
            for (const auto& l : runs[r].labels)
                c.push_back({l, false});
            fo.captions.push_back(std::move(c));
            fo.notes.push_back(f.exact[r] ? render::PanelCaption{}
                                          : render::PanelCaption{"(nearest earlier)", true});
        }
    };
    const int columns =
        std::min<int>(opt.columns > 0 ? opt.columns : int(runs.size()), int(runs.size()));
    nlohmann::json record;
    auto frameRecord = [&](const run::AlignedFrame& f) {
        nlohmann::json shows = nlohmann::json::array();
        for (std::size_t r = 0; r < runs.size(); ++r)
            shows.push_back(
                {{"t", runs[r].times[std::size_t(f.entry[r])]}, {"exact", bool(f.exact[r])}});
        return nlohmann::json{{"t", f.t}, {"runs", shows}};
    };

    // The movie: a frame every `interval` of simulated time, the panels at the frame's size.
    double draw_s = 0, encode_s = 0;
    std::vector<std::filesystem::path> written;
    const auto movie_frames = run::alignSnapshots(times, run::movieTimes(times, interval), tol);
    if (!movie_frames.empty()) {
        render::FigureOptions fo;
        fo.columns = columns;
        fo.width_px = rs.width;
        fo.dpi = rs.width / (17.0 / 2.54); // the sheet's text sizes on a 17 cm wide page
        fo.shared_world = true;
        std::unique_ptr<media::VideoWriter> video;
        const auto path = opt.out_dir / "movie.mp4";
        int marked = 0;
        for (const auto& f : movie_frames) {
            auto t0 = Clock::now();
            std::vector<Snapshot> panels;
            fo.captions.clear();
            fo.notes.clear();
            panelsOf(f, panels, fo);
            const Image img = evenSized(render::composeFigure(
                renderer, panels, rs, fmt::format("{}  -  {}", title, render::timeLabel(f.t)), fo));
            draw_s += since(t0);
            t0 = Clock::now();
            if (!video)
                video = std::make_unique<media::VideoWriter>(path.string(), img.width, img.height,
                                                             plan.fps, plan.crf, plan.preset);
            video->addFrame(img);
            encode_s += since(t0);
            marked += static_cast<int>(std::count(f.exact.begin(), f.exact.end(), false));
            forget(f);
        }
        const auto t0 = Clock::now();
        video->finish();
        encode_s += since(t0);
        written.push_back(path);
        record["movie"] = {{"file", "movie.mp4"},
                           {"frames", movie_frames.size()},
                           {"fps", plan.fps},
                           {"interval", interval},
                           {"marked_panels", marked},
                           {"t_first", movie_frames.front().t},
                           {"t_last", movie_frames.back().t}};
    }
    cache.clear();

    // The output times: every run's output.times, each as one PNG and a row of the sheet.
    std::set<double> wanted_set;
    for (const auto& p : runs)
        for (const double t : p.scene.output.times)
            wanted_set.insert(t);
    std::vector<double> wanted;
    for (const double t : wanted_set) // one PNG per distinct time
        if (wanted.empty() || t - wanted.back() > tol)
            wanted.push_back(t);
    const auto stills = run::alignSnapshots(times, wanted, tol);
    render::FigureOptions so;
    so.columns = columns;
    so.width_px = plan.figure_width;
    so.dpi = plan.figure_dpi;
    so.shared_world = true;
    std::vector<Snapshot> sheet;
    std::vector<std::vector<render::PanelCaption>> sheet_captions;
    std::vector<render::PanelCaption> sheet_notes;
    nlohmann::json still_records = nlohmann::json::array();
    const auto t_stills = Clock::now();
    for (const auto& f : stills) {
        std::vector<Snapshot> panels;
        so.captions.clear();
        so.notes.clear();
        panelsOf(f, panels, so);
        const auto path = opt.out_dir / fmt::format("t{:.3f}.png", f.t);
        media::writePng(
            path.string(),
            render::composeFigure(renderer, panels, rs,
                                  fmt::format("{}  -  {}", title, render::timeLabel(f.t)), so),
            so.dpi);
        written.push_back(path);
        auto rec = frameRecord(f);
        rec["file"] = path.filename().string();
        still_records.push_back(rec);
        sheet.insert(sheet.end(), panels.begin(), panels.end());
        sheet_captions.insert(sheet_captions.end(), so.captions.begin(), so.captions.end());
        sheet_notes.insert(sheet_notes.end(), so.notes.begin(), so.notes.end());
        cache.clear();
    }
    if (!sheet.empty()) {
        so.columns = columns;
        // The runs' captions once, over the first time's panels, when every time starts a row
        // of its own: the times below repeat the runs in the same places and keep only their
        // "t = ..." lines (and notes).
        if (runs.size() % std::size_t(columns) == 0)
            sheet_captions.resize(std::min(sheet_captions.size(), runs.size()));
        so.captions = sheet_captions;
        so.notes = sheet_notes;
        const auto path = opt.out_dir / "figure.png";
        media::writePng(path.string(), render::composeFigure(renderer, sheet, rs, title, so),
                        so.dpi);
        written.push_back(path);
    }
    const double stills_s = since(t_stills);

    record["runs"] = nlohmann::json::array();
    for (const auto& p : runs)
        record["runs"].push_back({{"dir", std::filesystem::absolute(p.run.dir).string()},
                                  {"name", runName(p.run.dir)},
                                  {"case", p.scene.name},
                                  {"status", p.run.status},
                                  {"labels", p.labels}});
    record["different_cases"] = mixed;
    record["stills"] = still_records;
    record["color_range"] = {rs.range_min, rs.range_max};
    record["seconds"] = {
        {"draw", draw_s}, {"encode", encode_s}, {"stills", stills_s}, {"total", since(t_start)}};
    const auto json_path = opt.out_dir / "compare.json";
    writeFileAtomic(json_path, record.dump(2) + "\n");
    written.push_back(json_path);

    say(opt.quiet, fmt::format("compared {} runs{} in {:.1f} s (movie: drawing {:.1f} s, "
                               "encoding {:.1f} s)",
                               runs.size(), mixed ? " of different cases" : "", since(t_start),
                               draw_s, encode_s));
    for (const auto& w : written)
        say(opt.quiet, "  wrote " + w.string());
    return 0;
}

} // namespace sph::app
