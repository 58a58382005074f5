#include "run_command.hpp"

#include "output_sink.hpp"
#include "sph/error.hpp"
#include "sph/run/driver.hpp"
#include "sph/run/run_directory.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fmt/format.h>
#include <fstream>
#include <omp.h>
#include <openssl/evp.h>
#include <unistd.h>

#ifndef SPH_VERSION
#define SPH_VERSION "unknown"
#endif

namespace sph::app {
namespace {

using Clock = std::chrono::steady_clock;

class Progress {
public:
    Progress(bool enabled, double end) : on_(enabled && isatty(STDERR_FILENO)), end_(end) {}
    void update(const Simulation& sim) {
        if (!on_)
            return;
        const auto now = Clock::now();
        if (now - last_ < std::chrono::milliseconds(200))
            return;
        last_ = now;
        if (sim.time() < 0) { // relaxing: the clock runs from -relax to 0
            std::fprintf(stderr, "\r\033[K  relaxing: t = %.4f s   steps %lld   dt %.2e",
                         sim.time(), static_cast<long long>(sim.steps()), sim.lastDt());
            return;
        }
        if (!started_) { // rates and ETA count from t = 0, after any relaxation
            started_ = true;
            start_ = now;
        }
        const double wall = std::chrono::duration<double>(now - start_).count();
        const double rate = double(sim.steps()) / std::max(wall, 1e-9);
        const double eta = sim.time() > 0 ? wall * (end_ - sim.time()) / sim.time() : 0.0;
        std::fprintf(stderr,
                     "\r\033[K  t = %.4f / %.3f s   steps %lld   %.0f steps/s   dt %.2e (%s)   "
                     "ETA %.0f s",
                     sim.time(), end_, static_cast<long long>(sim.steps()), rate, sim.lastDt(),
                     std::string(stepLimitName(sim.lastLimit())).c_str(), eta);
    }
    void done() {
        if (on_)
            std::fprintf(stderr, "\n");
    }

private:
    bool on_;
    double end_;
    bool started_ = false;
    Clock::time_point start_ = Clock::now(), last_{};
};

void say(bool quiet, const std::string& s) {
    if (!quiet)
        std::printf("%s\n", s.c_str());
}

/// The overrides of a command line: the quality preset's keys, then every --set (so --set wins).
std::vector<Override> parseSets(const std::vector<std::string>& sets,
                                const std::string& quality = {}) {
    std::vector<Override> out;
    for (const auto& s : qualitySets(quality))
        out.push_back(parseOverride(s));
    for (const auto& s : sets)
        out.push_back(parseOverride(s));
    return out;
}

void printNotes(const Scene& sc) {
    for (const auto& n : sc.notes)
        std::fprintf(stderr, "sphmovie: %s%s\n",
                     n.rfind("warning: ", 0) == 0 ? "" : "note: ", n.c_str());
}

} // namespace

std::string sha256File(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in)
        throw IoError("cannot read " + path.string() + " to hash it");
    EVP_MD_CTX* ctx = EVP_MD_CTX_new();
    EVP_DigestInit_ex(ctx, EVP_sha256(), nullptr);
    char buf[65536];
    while (in.read(buf, sizeof buf) || in.gcount() > 0)
        EVP_DigestUpdate(ctx, buf, static_cast<std::size_t>(in.gcount()));
    unsigned char md[EVP_MAX_MD_SIZE];
    unsigned int len = 0;
    EVP_DigestFinal_ex(ctx, md, &len);
    EVP_MD_CTX_free(ctx);
    std::string hex;
    for (unsigned int i = 0; i < len; ++i)
        hex += fmt::format("{:02x}", md[i]);
    return hex;
}

namespace {

/// What `sphmovie run` does at each stop: the run directory's files, the pictures, progress.
class CliSink : public run::RunSink {
public:
    CliSink(run::RunDirectoryWriter& files, OutputSink& media, Progress& progress, bool quiet,
            const Scene& sc)
        : files_(files), media_(media), progress_(progress), quiet_(quiet), sc_(sc) {}
    void step(const Simulation& s) override { progress_.update(s); }
    void relaxed(const Simulation& sim) override {
        progress_.done();
        say(quiet_,
            fmt::format("  relaxed {} s ({} steps, residual speed {:.2g} m/s){}",
                        sc_.solver.time.relax, sim.relaxSteps(), sim.relaxResidualSpeed(),
                        sc_.n_gate_particles
                            ? fmt::format("; removed the gate ({} particles)", sc_.n_gate_particles)
                            : std::string()));
    }
    void metrics(const Simulation&, const Metrics& m) override {
        files_.metrics(m);
        rows_.push_back(m);
    }
    const std::vector<Metrics>& rows() const { return rows_; }
    void snapshot(const Simulation& sim, const run::Event& ev) override {
        const Snapshot snap = sim.snapshot();
        files_.snapshot(snap, ev.frame, ev.panel);
        if (ev.frame)
            media_.frame(snap);
        if (ev.panel)
            media_.panel(snap);
    }

private:
    run::RunDirectoryWriter& files_;
    OutputSink& media_;
    Progress& progress_;
    bool quiet_;
    const Scene& sc_;
    std::vector<Metrics> rows_;
};

} // namespace

int runCommand(const RunOptions& opt) {
    if (opt.threads > 0)
        omp_set_num_threads(opt.threads);
    const Scene sc = loadScene(opt.case_file, parseSets(opt.sets, opt.quality));
    if (!opt.quiet)
        printNotes(sc);
    const std::filesystem::path dir =
        opt.out_dir.empty() ? "out" / std::filesystem::path(sc.name) : opt.out_dir;
    run::RunDirectoryWriter files(dir, sc);

    const std::size_t nf = sc.particles.n_fluid,
                      nb = sc.particles.nBoundary() - sc.n_gate_particles;
    say(opt.quiet,
        fmt::format("sphmovie {}: case '{}' ({})", SPH_VERSION, sc.name, opt.case_file.string()));
    std::string counts = fmt::format("  particles: {} fluid + {} boundary ({} wall, {} obstacle) "
                                     "= {}",
                                     nf, nb, sc.n_wall_particles, sc.n_obstacle_particles, nf + nb);
    if (sc.reference_particles > 0)
        counts += fmt::format("; {}: {} of which {} boundary",
                              sc.reference.empty() ? "reference" : sc.reference,
                              sc.reference_particles, sc.reference_boundary);
    say(opt.quiet, counts);
    say(opt.quiet, fmt::format("  dx = {} m, h = {:.4g} m, c0 = {:.3f} m/s, end = {} s, {} threads",
                               sc.solver.dx, sc.solver.h(), sc.solver.physics.c0,
                               sc.solver.time.end, omp_get_max_threads()));

    const auto wall0 = Clock::now();
    run::Driver driver(sc);
    const Simulation& sim = driver.simulation();
    Progress progress(!opt.quiet, sc.solver.time.end);
    OutputSink media(dir, sc.output, sc.render, sc.title);
    CliSink sink(files, media, progress, opt.quiet, sc);
    std::string status = "completed", error;
    try {
        driver.run(sink);
    } catch (const InstabilityError& e) {
        status = "unstable";
        error = e.what();
    }
    progress.done();
    std::vector<std::filesystem::path> written;
    if (status == "completed")
        written = media.finish();
    const double wall = std::chrono::duration<double>(Clock::now() - wall0).count();

    nlohmann::json j = run::runRecord(sc, sim, status, error, sink.rows());
    j["version"] = SPH_VERSION;
    j["case_file"] = opt.case_file.string();
    j["case_sha256"] = sha256File(opt.case_file);
    j["overrides"] = opt.sets;
    j["quality"] = opt.quality;
    j["notes"] = sc.notes;
    j["wall_s"] = wall;
    j["threads"] = omp_get_max_threads();
    const SinkTimes& mt = media.times();
    j["media_seconds"] = {{"draw", mt.draw},
                          {"png", mt.png},
                          {"encode", mt.encode},
                          {"figure", mt.figure},
                          {"snapshot_io", files.ioSeconds()}};
    j["media_fraction"] = (mt.draw + mt.png + mt.encode + mt.figure) / std::max(wall, 1e-9);
    if (!media.videoCodec().empty())
        j["video_codec"] = media.videoCodec();
    run::writeRunJson(dir, j);

    if (status != "completed")
        throw InstabilityError(error + fmt::format(" (metrics up to the failure are in {})",
                                                   run::RunFiles{dir}.metricsCsv().string()));
    say(opt.quiet, fmt::format("  done: {} steps to t = {} s in {:.1f} s ({:.0f} steps/s); media "
                               "{:.0f}% of the wall time",
                               sim.steps(), sim.time(), wall, double(sim.steps()) / wall,
                               100.0 * j["media_fraction"].get<double>()));
    for (const auto& [name, v] : j["errors"].items())
        if (!v.is_null())
            say(opt.quiet, fmt::format("  {:<22} {:+.4f}   {}", name, v.get<double>(),
                                       j["error_meanings"][name].get<std::string>()));
    for (const auto& w : written)
        say(opt.quiet, "  wrote " + w.string());
    const run::RunFiles rf{dir};
    say(opt.quiet, "  wrote " + rf.metricsCsv().string() + ", " + rf.runJson().string() +
                       (sc.output.vtk ? ", " + rf.pvd().string() : std::string()));
    return 0;
}

int checkCommand(const std::string& case_file, const std::vector<std::string>& sets,
                 const std::string& quality) {
    const Scene sc = loadScene(case_file, parseSets(sets, quality));
    printNotes(sc);
    std::printf("%s: ok\n  particles: %zu fluid + %zu boundary (%zu wall, %zu obstacle), %zu gate\n"
                "  dx = %g m, h = %g m, c0 = %.3f m/s, end = %g s, relax = %g s\n",
                case_file.c_str(), sc.particles.n_fluid,
                sc.particles.nBoundary() - sc.n_gate_particles, sc.n_wall_particles,
                sc.n_obstacle_particles, sc.n_gate_particles, sc.solver.dx, sc.solver.h(),
                sc.solver.physics.c0, sc.solver.time.end, sc.solver.time.relax);
    return 0;
}

int renderCommand(const RenderOptions& opt) {
    run::requireRunDirectory(opt.run_dir);
    const auto entries = run::readSnapshotIndex(opt.run_dir);
    const Scene sc = loadScene(run::RunFiles{opt.run_dir}.caseToml(), parseSets(opt.sets));
    const std::filesystem::path dir = opt.out_dir.empty() ? opt.run_dir : opt.out_dir;
    std::filesystem::create_directories(dir);
    OutputSink sink(dir, sc.output, sc.render, sc.title);
    for (const run::IndexEntry& e : entries) {
        const Snapshot s = run::readIndexedSnapshot(opt.run_dir, e);
        if (e.frame)
            sink.frame(s);
        if (e.panel)
            sink.panel(s);
    }
    const auto written = sink.finish();
    say(opt.quiet,
        fmt::format("rendered {} snapshots from {}", entries.size(), opt.run_dir.string()));
    for (const auto& w : written)
        say(opt.quiet, "  wrote " + w.string());
    return 0;
}

} // namespace sph::app
