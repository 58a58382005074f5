#include "run_command.hpp"

#include "output_sink.hpp"
#include "sph/append_file.hpp"
#include "sph/atomic_file.hpp"
#include "sph/error.hpp"
#include "sph/metrics.hpp"
#include "sph/simulation.hpp"
#include "sph/snapshot_io.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fmt/format.h>
#include <fstream>
#include <nlohmann/json.hpp>
#include <omp.h>
#include <openssl/evp.h>
#include <unistd.h>

#ifndef SPH_VERSION
#define SPH_VERSION "unknown"
#endif

namespace sph::app {
namespace {

using Clock = std::chrono::steady_clock;

struct Event {
    double t;
    bool metrics = false, frame = false, panel = false;
};

/// Output times of the plan, merged: metrics rows, movie frames and figure panels.
std::vector<Event> schedule(const OutputPlan& plan, double end) {
    std::vector<Event> ev;
    auto every = [&](double interval, auto flag) {
        if (!(interval > 0))
            return;
        const auto n = static_cast<long>(std::floor(end / interval + 1e-9));
        for (long k = 0; k <= n; ++k) {
            Event e{double(k) * interval};
            flag(e);
            ev.push_back(e);
        }
    };
    every(plan.metrics_interval, [](Event& e) { e.metrics = true; });
    if (plan.movie || plan.gif || plan.frames)
        every(plan.frame_interval, [](Event& e) { e.frame = true; });
    for (double t : plan.times)
        ev.push_back(Event{t, false, false, true});
    ev.push_back(Event{end, true, false, false});
    std::sort(ev.begin(), ev.end(), [](const Event& a, const Event& b) { return a.t < b.t; });
    std::vector<Event> merged;
    for (const Event& e : ev) {
        if (!merged.empty() && std::abs(merged.back().t - e.t) <= 1e-9 * std::max(1.0, e.t)) {
            merged.back().metrics |= e.metrics;
            merged.back().frame |= e.frame;
            merged.back().panel |= e.panel;
        } else {
            merged.push_back(e);
        }
    }
    return merged;
}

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

std::vector<Override> parseSets(const std::vector<std::string>& sets) {
    std::vector<Override> out;
    for (const auto& s : sets)
        out.push_back(parseOverride(s));
    return out;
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

int runCommand(const RunOptions& opt) {
    if (opt.threads > 0)
        omp_set_num_threads(opt.threads);
    const Scene sc = loadScene(opt.case_file, parseSets(opt.sets));
    const std::filesystem::path dir =
        opt.out_dir.empty() ? "out" / std::filesystem::path(sc.name) : opt.out_dir;
    std::filesystem::create_directories(dir);
    std::filesystem::create_directories(dir / "snapshots");
    if (sc.output.vtk)
        std::filesystem::create_directories(dir / "vtk");
    writeFileAtomic(dir / "case.toml", sc.effective_toml);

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
    Simulation sim(sc.solver, sc.particles, sc.domain, sc.name, sc.title);
    sim.setViewBounds(sc.view);
    Progress progress(!opt.quiet, sc.solver.time.end);
    if (sc.solver.time.relax > 0 || sc.n_gate_particles > 0) {
        sim.relax(sc.solver.time.relax, sc.solver.time.relax_tau,
                  [&](const Simulation& s) { progress.update(s); });
        progress.done();
        say(opt.quiet,
            fmt::format("  relaxed {} s ({} steps, residual speed {:.2g} m/s){}",
                        sc.solver.time.relax, sim.relaxSteps(), sim.relaxResidualSpeed(),
                        sc.n_gate_particles
                            ? fmt::format("; removed the gate ({} particles)", sc.n_gate_particles)
                            : std::string()));
    }
    OutputSink sink(dir, sc.output, sc.render, sc.title);
    AppendFile csv(dir / "metrics.csv", metricsCsvHeader(sc.metrics) + "\n");
    AppendFile index(dir / "snapshots" / "index.csv", "file,t,step,frame,panel\n");
    PvdSeries pvd(dir / "series.pvd");
    int snap_no = 0;
    double io_s = 0;
    std::string status = "completed", error;

    try {
        for (const Event& ev : schedule(sc.output, sc.solver.time.end)) {
            sim.advanceTo(ev.t, [&](const Simulation& s) { progress.update(s); });
            if (ev.metrics) {
                csv.append(metricsCsvRow(measureMetrics(sim, sc.metrics), sc.metrics) + "\n");
            }
            if (ev.frame || ev.panel) {
                const Snapshot snap = sim.snapshot();
                const auto t0 = Clock::now();
                const std::string name = fmt::format("{:05d}", snap_no++);
                writeSnapshot(dir / "snapshots" / (name + ".sphsnap"), snap);
                index.append(fmt::format("{}.sphsnap,{:.9g},{},{},{}\n", name, snap.time, snap.step,
                                         int(ev.frame), int(ev.panel)));
                if (sc.output.vtk) {
                    writeVtp(dir / "vtk" / (name + ".vtp"), snap);
                    pvd.add(snap.time, "vtk/" + name + ".vtp");
                }
                io_s += std::chrono::duration<double>(Clock::now() - t0).count();
                if (ev.frame)
                    sink.frame(snap);
                if (ev.panel)
                    sink.panel(snap);
            }
        }
    } catch (const InstabilityError& e) {
        status = "unstable";
        error = e.what();
    }
    progress.done();
    std::vector<std::filesystem::path> written;
    if (status == "completed")
        written = sink.finish();
    const double wall = std::chrono::duration<double>(Clock::now() - wall0).count();

    nlohmann::json j;
    j["version"] = SPH_VERSION;
    j["status"] = status;
    if (!error.empty())
        j["error"] = error;
    j["case_file"] = opt.case_file.string();
    j["case_sha256"] = sha256File(opt.case_file);
    j["overrides"] = opt.sets;
    j["name"] = sc.name;
    j["n_fluid"] = nf;
    j["n_boundary"] = nb;
    j["n_wall"] = sc.n_wall_particles;
    j["n_obstacle"] = sc.n_obstacle_particles;
    j["n_gate"] = sc.n_gate_particles;
    j["relax_steps"] = sim.relaxSteps();
    j["steps"] = sim.steps();
    j["t_end"] = sim.time();
    j["wall_s"] = wall;
    j["threads"] = omp_get_max_threads();
    j["fluid_lost"] = sim.lostCount();
    nlohmann::json limits;
    for (int l = 0; l < 5; ++l)
        limits[std::string(stepLimitName(static_cast<StepLimit>(l)))] = sim.limitCounts()[l];
    j["step_limits"] = limits;
    nlohmann::json phases;
    for (int p = 0; p < PhaseTimes::Count; ++p)
        phases[std::string(PhaseTimes::names[p])] = sim.phaseTimes().seconds[p];
    j["solver_seconds"] = phases;
    const SinkTimes& mt = sink.times();
    j["media_seconds"] = {{"draw", mt.draw},
                          {"png", mt.png},
                          {"encode", mt.encode},
                          {"figure", mt.figure},
                          {"snapshot_io", io_s}};
    j["media_fraction"] = (mt.draw + mt.png + mt.encode + mt.figure) / std::max(wall, 1e-9);
    if (!sink.videoCodec().empty())
        j["video_codec"] = sink.videoCodec();
    j["settings"] = nlohmann::json::parse(sc.effective_json);
    writeFileAtomic(dir / "run.json", j.dump(2) + "\n");

    if (status != "completed")
        throw InstabilityError(error + fmt::format(" (metrics up to the failure are in {})",
                                                   (dir / "metrics.csv").string()));
    say(opt.quiet, fmt::format("  done: {} steps to t = {} s in {:.1f} s ({:.0f} steps/s); media "
                               "{:.0f}% of the wall time",
                               sim.steps(), sim.time(), wall, double(sim.steps()) / wall,
                               100.0 * j["media_fraction"].get<double>()));
    for (const auto& w : written)
        say(opt.quiet, "  wrote " + w.string());
    say(opt.quiet, "  wrote " + (dir / "metrics.csv").string() + ", " +
                       (dir / "run.json").string() + ", " + (dir / "series.pvd").string());
    return 0;
}

int checkCommand(const std::string& case_file, const std::vector<std::string>& sets) {
    const Scene sc = loadScene(case_file, parseSets(sets));
    std::printf("%s: ok\n  particles: %zu fluid + %zu boundary (%zu wall, %zu obstacle), %zu gate\n"
                "  dx = %g m, h = %g m, c0 = %.3f m/s, end = %g s, relax = %g s\n",
                case_file.c_str(), sc.particles.n_fluid,
                sc.particles.nBoundary() - sc.n_gate_particles, sc.n_wall_particles,
                sc.n_obstacle_particles, sc.n_gate_particles, sc.solver.dx, sc.solver.h(),
                sc.solver.physics.c0, sc.solver.time.end, sc.solver.time.relax);
    return 0;
}

int renderCommand(const RenderOptions& opt) {
    const auto case_file = opt.run_dir / "case.toml";
    const auto index_file = opt.run_dir / "snapshots" / "index.csv";
    if (!std::filesystem::exists(case_file) || !std::filesystem::exists(index_file))
        throw InputError(fmt::format("'{}' is not a sphmovie run directory (expected {} and {}); "
                                     "run `sphmovie run CASE -o DIR` first",
                                     opt.run_dir.string(), case_file.string(),
                                     index_file.string()));
    const Scene sc = loadScene(case_file, parseSets(opt.sets));
    const std::filesystem::path dir = opt.out_dir.empty() ? opt.run_dir : opt.out_dir;
    std::filesystem::create_directories(dir);
    OutputSink sink(dir, sc.output, sc.render, sc.title);
    std::ifstream in(index_file);
    std::string line;
    std::getline(in, line); // header
    int n = 0;
    while (std::getline(in, line)) {
        if (line.empty())
            continue;
        const auto c1 = line.find(','), c4 = line.rfind(','), c3 = line.rfind(',', c4 - 1);
        if (c1 == std::string::npos || c3 == std::string::npos)
            throw IoError(index_file.string() + ": malformed line '" + line + "'");
        const Snapshot s = readSnapshot(opt.run_dir / "snapshots" / line.substr(0, c1));
        if (line.substr(c3 + 1, c4 - c3 - 1) == "1")
            sink.frame(s);
        if (line.substr(c4 + 1) == "1")
            sink.panel(s);
        ++n;
    }
    const auto written = sink.finish();
    say(opt.quiet, fmt::format("rendered {} snapshots from {}", n, opt.run_dir.string()));
    for (const auto& w : written)
        say(opt.quiet, "  wrote " + w.string());
    return 0;
}

} // namespace sph::app
