#include "sph/run/run_directory.hpp"

#include "sph/atomic_file.hpp"
#include "sph/error.hpp"
#include "sph/run/driver.hpp"
#include "sph/run/errors.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fmt/format.h>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string_view>

namespace fs = std::filesystem;

namespace sph::run {
namespace {

constexpr const char* kIndexHeader = "file,t,step,frame,panel";

fs::path prepared(const fs::path& dir, const Scene& scene) {
    const RunFiles f{dir};
    fs::create_directories(f.snapshots());
    if (scene.output.vtk)
        fs::create_directories(f.vtk());
    writeFileAtomic(RunFiles{dir}.caseToml(), scene.effective_toml);
    return dir;
}

} // namespace

RunDirectoryWriter::RunDirectoryWriter(fs::path dir, const Scene& scene)
    : dir_(prepared(dir, scene)), spec_(scene.metrics), vtk_(scene.output.vtk),
      h5part_(scene.output.snapshot_format == SnapshotFormat::H5part),
      metrics_(RunFiles{dir_}.metricsCsv(), metricsCsvHeader(scene.metrics) + "\n"),
      index_(RunFiles{dir_}.index(), std::string(kIndexHeader) + "\n") {
    if (!scene.gauges.empty())
        gauges_ = std::make_unique<AppendFile>(RunFiles{dir_}.gaugesCsv(),
                                               gaugesCsvHeader(scene.gauges) + "\n");
    if (vtk_)
        vtk_series_ = std::make_unique<VtkSeries>(RunFiles{dir_}.pvd(), RunFiles::kVtkDir);
}

void RunDirectoryWriter::metrics(const Metrics& m) {
    metrics_.append(metricsCsvRow(m, spec_) + "\n");
}

void RunDirectoryWriter::gauges(const GaugeRow& row) {
    if (gauges_)
        gauges_->append(gaugesCsvRow(row) + "\n");
}

void RunDirectoryWriter::snapshot(const Snapshot& s, bool frame, bool panel) {
    const auto t0 = std::chrono::steady_clock::now();
    const std::string name = fmt::format("{:05d}", count_++);
    const std::string file = name + (h5part_ ? ".h5part" : ".sphsnap");
    const fs::path path = RunFiles{dir_}.snapshots() / file;
    if (h5part_)
        writeSnapshotH5Part(path, s);
    else
        writeSnapshot(path, s);
    index_.append(
        fmt::format("{},{:.9g},{},{},{}\n", file, s.time, s.step, int(frame), int(panel)));
    if (vtk_)
        vtk_series_->add(s, name);
    io_s_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

fs::path RunFiles::frame(int index) const {
    return frames() / fmt::format("{:05d}.png", index);
}

namespace {

/// True when `name`, without the ".tmp" of a write in progress, is a run's numbered file: five
/// or more digits and one of `suffixes` (00012.sphsnap, 00012_fluid.vtp).
bool numberedRunFile(std::string_view name, const std::vector<std::string_view>& suffixes) {
    if (name.ends_with(".tmp"))
        name.remove_suffix(4);
    std::size_t digits = 0;
    while (digits < name.size() && name[digits] >= '0' && name[digits] <= '9')
        ++digits;
    if (digits < 5)
        return false;
    name.remove_prefix(digits);
    return std::find(suffixes.begin(), suffixes.end(), name) != suffixes.end();
}

} // namespace

PreviousRun readPreviousRun(const fs::path& dir) {
    const RunFiles f{dir};
    std::error_code ec;
    PreviousRun p;
    p.present = fs::exists(f.runJson(), ec) || fs::exists(f.metricsCsv(), ec) ||
                fs::exists(f.snapshots(), ec);
    if (!p.present)
        return p;
    try {
        if (const auto j = readRunJson(dir))
            p.status = j->value("status", "");
    } catch (const std::exception&) { // not JSON, or a status that is not a string: unknown
    }
    if (fs::is_regular_file(f.caseToml(), ec)) {
        try {
            p.case_toml = readTextFile(f.caseToml());
        } catch (const IoError&) {
        }
    }
    p.checkpoint = fs::is_regular_file(f.checkpoint(), ec);
    return p;
}

void removeRunFiles(const fs::path& dir) {
    const RunFiles f{dir};
    const auto remove = [](const fs::path& file) { // throws when one is there and stays
        fs::remove(file);
        fs::remove(file.string() + ".tmp");
    };
    for (const fs::path& file : {f.caseToml(), f.metricsCsv(), f.gaugesCsv(), f.runJson(), f.pvd(),
                                 f.checkpoint(), f.movie(), f.gif(), f.index()})
        remove(file);
    for (const FigureFormat format : {FigureFormat::Png, FigureFormat::Pdf, FigureFormat::Svg})
        remove(f.figure(format));
    for (const bool bore_profile : {false, true})
        for (const char* format : {"png", "pdf"})
            remove(f.plot(bore_profile, format));
    for (const char* format : {"png", "pdf"})
        remove(f.gaugesPlot(format));
    const struct {
        fs::path folder;
        std::vector<std::string_view> suffixes;
    } folders[] = {{f.snapshots(), {".sphsnap", ".h5part"}},
                   {f.vtk(), {".vtm", "_fluid.vtp", "_boundary.vtp"}},
                   {f.frames(), {".png"}}};
    for (const auto& [folder, suffixes] : folders) {
        std::error_code ec;
        if (!fs::is_directory(fs::symlink_status(folder, ec)))
            continue;
        std::vector<fs::path> files; // listed first: removing while iterating is unspecified
        for (const fs::directory_entry& e : fs::directory_iterator(folder))
            if (e.is_regular_file() && numberedRunFile(e.path().filename().string(), suffixes))
                files.push_back(e.path());
        for (const fs::path& file : files)
            fs::remove(file);
        fs::remove(folder, ec); // only when nothing of the user's is left in it
    }
}

std::string readTextFile(const fs::path& file) {
    std::ifstream in(file, std::ios::binary);
    if (!in)
        throw IoError("cannot read " + file.string());
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (in.bad())
        throw IoError("cannot read " + file.string());
    return text;
}

void requireRunDirectory(const fs::path& dir) {
    const RunFiles f{dir};
    if (!fs::is_regular_file(f.caseToml()) || !fs::is_regular_file(f.index()))
        throw InputError(fmt::format("'{}' is not a sphmovie run directory (expected {} and {}); "
                                     "run `sphmovie run CASE -o DIR` first",
                                     dir.string(), f.caseToml().string(), f.index().string()));
}

std::vector<IndexEntry> readSnapshotIndex(const fs::path& run_dir) {
    const fs::path file = RunFiles{run_dir}.index();
    std::ifstream in(file);
    if (!in)
        throw IoError("cannot read " + file.string());
    std::string line;
    if (!std::getline(in, line) || line != kIndexHeader)
        throw IoError(fmt::format("{}: first line must be '{}'", file.string(), kIndexHeader));
    std::vector<IndexEntry> out;
    int lineno = 1;
    while (std::getline(in, line)) {
        ++lineno;
        if (line.empty())
            continue;
        auto bad = [&](const std::string& why) {
            return IoError(fmt::format("{}:{}: {} in '{}' (expected {})", file.string(), lineno,
                                       why, line, "NNNNN.sphsnap,t,step,frame,panel"));
        };
        std::stringstream ss(line);
        std::string cells[5], extra;
        for (auto& c : cells)
            if (!std::getline(ss, c, ','))
                throw bad("too few fields");
        if (std::getline(ss, extra, ','))
            throw bad("too many fields");
        IndexEntry e;
        e.file = cells[0];
        if (e.file.empty() || e.file.find('/') != std::string::npos ||
            e.file.find('\\') != std::string::npos || e.file == "." || e.file == "..")
            throw bad("snapshot name is not a plain file name inside snapshots/");
        try {
            std::size_t used = 0;
            e.t = std::stod(cells[1], &used);
            if (used != cells[1].size() || !std::isfinite(e.t))
                throw bad("time is not a finite number");
            e.step = std::stoll(cells[2], &used);
            if (used != cells[2].size())
                throw bad("step is not an integer");
        } catch (const std::logic_error&) {
            throw bad("unreadable number");
        }
        if ((cells[3] != "0" && cells[3] != "1") || (cells[4] != "0" && cells[4] != "1"))
            throw bad("frame and panel must be 0 or 1");
        e.frame = cells[3] == "1";
        e.panel = cells[4] == "1";
        out.push_back(std::move(e));
    }
    return out;
}

Snapshot readIndexedSnapshot(const fs::path& run_dir, const IndexEntry& e,
                             const SmoothingKernel& run) {
    Snapshot s = readAnySnapshot(RunFiles{run_dir}.snapshots() / e.file); // .sphsnap or .h5part
    if (!(s.h > 0)) {
        s.kernel = run.type;
        s.h = run.h;
    }
    return s;
}

void writeRunJson(const fs::path& dir, const nlohmann::json& j) {
    writeFileAtomic(RunFiles{dir}.runJson(), j.dump(2) + "\n");
}

std::optional<nlohmann::json> readRunJson(const fs::path& dir) {
    const fs::path file = RunFiles{dir}.runJson();
    std::ifstream in(file);
    if (!in)
        return std::nullopt;
    try {
        return nlohmann::json::parse(in);
    } catch (const nlohmann::json::exception& e) {
        throw IoError(file.string() + " is not valid JSON: " + e.what());
    }
}

nlohmann::json runRecord(const Scene& sc, const Simulation& sim, const std::string& status,
                         const std::string& error, const std::vector<Metrics>& rows) {
    nlohmann::json j;
    j["status"] = status;
    if (!error.empty())
        j["error"] = error;
    j["name"] = sc.name;
    j["n_fluid"] = sc.n_fluid_particles;
    j["n_boundary"] = sc.nBoundaryParticles();
    j["n_wall"] = sc.n_wall_particles;
    j["n_obstacle"] = sc.n_obstacle_particles;
    j["n_gate"] = sc.n_gate_particles;
    j["relax_steps"] = sim.relaxSteps();
    j["steps"] = sim.steps();
    j["t_end"] = sim.time();
    j["fluid_lost"] = sim.lostCount();
    nlohmann::json limits;
    for (int l = 0; l < 5; ++l)
        limits[std::string(stepLimitName(static_cast<StepLimit>(l)))] = sim.limitCounts()[l];
    j["step_limits"] = limits;
    nlohmann::json phases;
    for (int p = 0; p < PhaseTimes::Count; ++p)
        phases[std::string(PhaseTimes::names[p])] = sim.phaseTimes().seconds[p];
    j["solver_seconds"] = phases;
    // The thread-seconds each phase's teams of threads spent idle at their ends (the time
    // from a thread's finish of its share to the last thread's), and their total.
    nlohmann::json waits;
    double wait_total = 0;
    for (int p = 0; p < PhaseTimes::Count; ++p) {
        waits[std::string(PhaseTimes::names[p])] = sim.phaseTimes().wait[p];
        wait_total += sim.phaseTimes().wait[p];
    }
    waits["total"] = wait_total;
    j["thread_wait_seconds"] = waits;
    j["neighbour_builds"] = sim.neighbourBuilds();
    nlohmann::json errors = nlohmann::json::object(), meaning = nlohmann::json::object();
    for (const ErrorMetric& e : errorMetrics(sc, sim.storedParticles(), rows)) {
        errors[e.name] = std::isfinite(e.value) ? nlohmann::json(e.value) : nlohmann::json();
        meaning[e.name] = e.meaning;
    }
    j["errors"] = errors;
    j["error_meanings"] = meaning;
    nlohmann::json ref = nlohmann::json::object();
    for (const auto& [name, v] : referenceValues(sc))
        ref[name] = v;
    j["reference"] = ref;
    j["settings"] = nlohmann::json::parse(sc.effective_json);
    if (!sc.gauges.empty()) {
        nlohmann::json gauges = nlohmann::json::array();
        for (const GaugeSpec& g : sc.gauges) {
            nlohmann::json e;
            e["name"] = g.name;
            e["kind"] = std::string(gaugeKindName(g.kind));
            if (g.kind == GaugeKind::Elevation)
                e["x"] = g.x;
            else
                e["point"] = {g.x, g.y};
            e["columns"] = gaugeColumns({g});
            gauges.push_back(e);
        }
        j["gauges"] = gauges;
        j["gauges_file"] = RunFiles{""}.gaugesCsv().string();
    }
    return j;
}

} // namespace sph::run

// ------------------------------------------------------------------------------ resuming

namespace sph::run {
namespace {

/// The header and the lines of a CSV file whose first field is kept by `keep(line)`.
std::vector<std::string> csvLines(const fs::path& file, std::string& header) {
    std::ifstream in(file);
    if (!in || !std::getline(in, header))
        throw IoError("cannot read " + file.string() + " to resume the run");
    std::vector<std::string> out;
    for (std::string line; std::getline(in, line);)
        if (!line.empty())
            out.push_back(line);
    return out;
}

double leadingTime(const std::string& line) {
    return std::strtod(line.c_str(), nullptr);
}

} // namespace

RunDirectoryWriter::Previous RunDirectoryWriter::readPrevious(const fs::path& dir) {
    Previous p;
    std::string header;
    p.metrics_rows = csvLines(RunFiles{dir}.metricsCsv(), header);
    std::error_code ec;
    if (fs::is_regular_file(RunFiles{dir}.gaugesCsv(), ec))
        p.gauge_rows = csvLines(RunFiles{dir}.gaugesCsv(), header);
    p.index = readSnapshotIndex(dir);
    return p;
}

RunDirectoryWriter::RunDirectoryWriter(fs::path dir, const Scene& scene, double t,
                                       std::vector<IndexEntry>& kept)
    : RunDirectoryWriter(dir, scene, t, kept, readPrevious(dir)) {}

// `previous` is read before the delegated constructor starts the files afresh.
RunDirectoryWriter::RunDirectoryWriter(fs::path dir, const Scene& scene, double t,
                                       std::vector<IndexEntry>& kept, Previous previous)
    : RunDirectoryWriter(std::move(dir), scene) {
    const double eps = 1e-9 * std::max(1.0, std::abs(t));
    for (const std::string& row : previous.metrics_rows)
        if (leadingTime(row) <= t + eps)
            metrics_.append(row + "\n");
    if (gauges_)
        for (const std::string& row : previous.gauge_rows)
            if (leadingTime(row) <= t + eps)
                gauges_->append(row + "\n");
    kept.clear();
    for (const IndexEntry& e : previous.index) {
        const fs::path snap = RunFiles{dir_}.snapshots() / e.file;
        if (e.t > t + eps) {
            std::error_code ec;
            fs::remove(snap, ec);
            continue;
        }
        index_.append(
            fmt::format("{},{:.9g},{},{},{}\n", e.file, e.t, e.step, int(e.frame), int(e.panel)));
        if (vtk_) // its VTK files are on disk (a .sphsnap read back has no ids to write them)
            vtk_series_->relist(e.t, fs::path(e.file).stem().string());
        kept.push_back(e);
    }
    count_ = int(kept.size());
    // Moving walls: the next snapshot's boundary block is new unless the walls are where the
    // last kept snapshot has them.
    if (vtk_ && !scene.moving_bodies.empty() && !kept.empty()) {
        const Snapshot last = readAnySnapshot(RunFiles{dir_}.snapshots() / kept.back().file);
        std::vector<double> x, y;
        for (std::size_t i = 0; i < last.size(); ++i)
            if (last.kind[i] == ParticleKind::Boundary) {
                x.push_back(last.x[i]);
                y.push_back(last.y[i]);
            }
        vtk_series_->relistedBoundary(std::move(x), std::move(y));
    }
}

namespace {

bool wholeNumber(const std::string& cell) {
    char* end = nullptr;
    std::strtod(cell.c_str(), &end);
    return !cell.empty() && end == cell.c_str() + cell.size();
}

std::size_t fieldCount(const std::string& line) {
    return std::size_t(std::count(line.begin(), line.end(), ',')) + 1;
}

/// The rows of a CSV `file` up to time `t` (its first column) against the case's `header` and
/// the times `due` the schedule gives up to `t`.
void checkRowsUpTo(const fs::path& file, const std::string& expected_header,
                   const std::vector<double>& due, double t, const char* what) {
    std::string header;
    const std::vector<std::string> lines = csvLines(file, header);
    const auto refuse = [&](const std::string& why) {
        return IoError(fmt::format("{}: {}; it does not belong with the checkpoint, so the run "
                                   "cannot be resumed (start it again with --force)",
                                   file.string(), why));
    };
    if (header != expected_header)
        throw refuse(
            fmt::format("its columns '{}' are not this case's '{}'", header, expected_header));
    const double eps = 1e-9 * std::max(1.0, std::abs(t));
    std::size_t k = 0;
    for (std::size_t n = 0; n < lines.size(); ++n) {
        const std::string& line = lines[n];
        if (!(leadingTime(line) <= t + eps))
            continue; // after the checkpoint: dropped and made again
        std::stringstream ss(line);
        std::size_t fields = 0;
        bool numbers = true;
        for (std::string c; std::getline(ss, c, ',');) {
            ++fields;
            numbers &= wholeNumber(c);
        }
        if (fields != fieldCount(header) || !numbers || line.back() == ',')
            throw refuse(fmt::format("line {} is not a whole row ('{}')", n + 2, line));
        if (k >= due.size() ||
            std::abs(leadingTime(line) - due[k]) > 1e-6 * std::max(1.0, std::abs(due[k])))
            throw refuse(fmt::format("line {} at t = {} is not the case's {} {} (t = {})", n + 2,
                                     leadingTime(line), what, k + 1,
                                     k < due.size() ? fmt::format("{}", due[k]) : "(none due)"));
        ++k;
    }
    if (k != due.size())
        throw refuse(fmt::format("it holds {} {}s up to the checkpoint at t = {} s, the case's "
                                 "schedule has {}",
                                 k, what, t, due.size()));
}

} // namespace

void checkResumeFiles(const fs::path& dir, const Scene& scene, double t) {
    const RunFiles f{dir};
    const auto events = schedule(scene.output, scene.solver.time.end, !scene.gauges.empty());
    const double eps = 1e-9 * std::max(1.0, std::abs(t));
    std::vector<double> metrics, gauges, snapshots;
    for (const Event& e : events) {
        if (e.t > t + eps)
            break;
        if (e.metrics)
            metrics.push_back(e.t);
        if (e.gauges)
            gauges.push_back(e.t);
        if (e.snapshot())
            snapshots.push_back(e.t);
    }
    checkRowsUpTo(f.metricsCsv(), metricsCsvHeader(scene.metrics), metrics, t, "metrics row");
    if (!scene.gauges.empty())
        checkRowsUpTo(f.gaugesCsv(), gaugesCsvHeader(scene.gauges), gauges, t, "gauges row");
    std::size_t k = 0;
    for (const IndexEntry& e : readSnapshotIndex(dir)) {
        if (e.t > t + eps)
            continue;
        if (k >= snapshots.size() ||
            std::abs(e.t - snapshots[k]) > 1e-6 * std::max(1.0, std::abs(snapshots[k])))
            throw IoError(
                fmt::format("{}: snapshot {} at t = {} is not the case's snapshot {} "
                            "(t = {}); it does not belong with the checkpoint, so the "
                            "run cannot be resumed (start it again with --force)",
                            f.index().string(), e.file, e.t, k + 1,
                            k < snapshots.size() ? fmt::format("{}", snapshots[k]) : "none due"));
        ++k;
    }
    if (k != snapshots.size())
        throw IoError(fmt::format("{}: it lists {} snapshots up to the checkpoint at t = {} s, "
                                  "the case's schedule has {}; it does not belong with the "
                                  "checkpoint, so the run cannot be resumed (start it again with "
                                  "--force)",
                                  f.index().string(), k, t, snapshots.size()));
}

std::vector<Metrics> readMetricsRows(const fs::path& run_dir) {
    std::string header;
    const auto lines = csvLines(RunFiles{run_dir}.metricsCsv(), header);
    std::vector<std::string> names;
    std::stringstream hs(header);
    for (std::string c; std::getline(hs, c, ',');)
        names.push_back(c);
    static const std::vector<std::pair<std::string, double Metrics::*>> kColumns = {
        {"t", &Metrics::t},
        {"dt", &Metrics::dt},
        {"ekin", &Metrics::ekin},
        {"epot", &Metrics::epot},
        {"eint", &Metrics::eint},
        {"umax", &Metrics::umax},
        {"rho_min", &Metrics::rho_min},
        {"rho_max", &Metrics::rho_max},
        {"front_x", &Metrics::front_x},
        {"column_height", &Metrics::column_height},
        {"bore_x", &Metrics::bore_x},
        {"bore_height", &Metrics::bore_height},
        {"p_bottom_ratio", &Metrics::p_bottom_ratio},
        {"p_spread", &Metrics::p_spread},
        {"wall_layer_excess", &Metrics::wall_layer_excess}};
    std::vector<Metrics> rows;
    for (const std::string& line : lines) {
        std::vector<std::string> cells;
        std::stringstream ss(line);
        for (std::string c; std::getline(ss, c, ',');)
            cells.push_back(c);
        if (cells.size() != names.size())
            break; // a torn last record
        Metrics m;
        for (std::size_t k = 0; k < names.size(); ++k) {
            const double v = std::strtod(cells[k].c_str(), nullptr);
            for (const auto& [name, member] : kColumns)
                if (name == names[k])
                    m.*member = v;
            if (names[k] == "steps")
                m.steps = std::int64_t(v);
            if (names[k] == "n_fluid_inside")
                m.n_fluid_inside = std::size_t(v);
        }
        rows.push_back(m);
    }
    return rows;
}

} // namespace sph::run
