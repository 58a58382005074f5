#include "run_command.hpp"

#include "cli_common.hpp"
#include "outputs.hpp"
#include "process_tuning.hpp"
#include "progress.hpp"
#include "run_lock.hpp"
#include "run_record.hpp"
#include "sph/error.hpp"
#include "sph/media/video.hpp"
#include "sph/run/checkpoint.hpp"
#include "sph/run/driver.hpp"
#include "sph/run/run_directory.hpp"
#include "stop_signals.hpp"
#include "version.hpp"

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <fmt/format.h>
#include <memory>
#include <omp.h>

namespace sph::app {
namespace {

using Clock = std::chrono::steady_clock;

/// What `sphmovie run` does at each stop: the run directory's files, the pictures, progress,
/// checkpoints; and whether a signal asked it to stop.
class CliSink : public run::RunSink {
public:
    /// `prior` is what the run cost before this process, which started at `wall0`: each
    /// checkpoint carries the sum.
    CliSink(run::RunDirectoryWriter& files, Outputs& out, Progress& progress,
            const StopSignals& signals, bool quiet, const Scene& sc, std::vector<Metrics> rows,
            const run::RunCost& prior, Clock::time_point wall0)
        : files_(files), out_(out), progress_(progress), signals_(signals), quiet_(quiet), sc_(sc),
          rows_(std::move(rows)), prior_(prior), wall0_(wall0) {}
    void step(const Simulation& s) override {
        out_.stepped(s);
        progress_.update(s);
    }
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
    void gauges(const Simulation&, const run::GaugeRow& g) override { files_.gauges(g); }
    void snapshot(const Simulation& sim, const run::Event& ev) override {
        // The copy is the only work left on the solver's thread; files and pictures are the
        // output thread's, in the order of the stops.
        auto snap = std::make_shared<const Snapshot>(sim.snapshot());
        out_.post([this, snap, frame = ev.frame, panel = ev.panel] {
            files_.snapshot(*snap, frame, panel);
            out_.media().add(*snap, frame, panel);
        });
    }
    void checkpoint(const Simulation& sim) override { writeCheckpoint(sim); }
    bool stopRequested() override { return signals_.received() != 0; }

    /// Queued behind the snapshots before it (a checkpoint must not get ahead of them on disk),
    /// so the solver steps on while they are written.
    /// The cost up to the checkpoint: the solver's times and its wait for the output thread read
    /// here, the output thread's stages and file I/O there, each on the thread that keeps them.
    void writeCheckpoint(const Simulation& sim) {
        auto ck = std::make_shared<run::Checkpoint>(
            run::Checkpoint{run::sha256Hex(sc_.effective_toml), sim.state(), prior_});
        ck->cost.wall_s += std::chrono::duration<double>(Clock::now() - wall0_).count();
        ck->cost += solverCost(sim);
        addGovernor(ck->cost, out_.governor());
        ck->cost.media[run::RunCost::SolverWaited] += out_.worker().waitedSeconds();
        out_.post([this, ck] {
            addOutputThreadStages(ck->cost, out_.media().times(), files_.ioSeconds());
            run::writeCheckpoint(run::RunFiles{files_.dir()}.checkpoint(), *ck);
        });
    }
    const std::vector<Metrics>& rows() const { return rows_; }

private:
    run::RunDirectoryWriter& files_;
    Outputs& out_;
    Progress& progress_;
    const StopSignals& signals_;
    bool quiet_;
    const Scene& sc_;
    std::vector<Metrics> rows_;
    run::RunCost prior_;
    Clock::time_point wall0_;
};

/// SPH_TEAM_SCHEDULE=N (a test hook): the solver's team cycles from -j down to 1, N steps each,
/// to show that the team may change between steps without changing a bit. 0 when unset.
long schedulePeriod() {
    const char* v = std::getenv("SPH_TEAM_SCHEDULE");
    if (!v || !*v)
        return 0;
    char* end = nullptr;
    const long n = std::strtol(v, &end, 10);
    if (*end != '\0' || n < 1)
        throw InputError(fmt::format("SPH_TEAM_SCHEDULE={}: give a whole number of steps >= 1 "
                                     "(or unset it)",
                                     v));
    return n;
}

ThreadGovernor::Mode governorMode(const RunOptions& opt) {
    if (schedulePeriod() > 0)
        return ThreadGovernor::Mode::Schedule;
    return opt.fixed_threads ? ThreadGovernor::Mode::Fixed : ThreadGovernor::Mode::Adaptive;
}

/// What an earlier run in a directory is, for the message that refuses to replace it.
std::string describePrevious(const run::PreviousRun& p) {
    if (p.status == "completed")
        return "a completed run";
    if (p.status == "unstable")
        return "a run that went unstable";
    if (p.status == "interrupted")
        return "an interrupted run";
    if (p.status == "running")
        return "a run that is still running or was killed";
    if (p.status == "failed")
        return "a run that failed";
    return "another run (run.json, metrics.csv or snapshots/)";
}

/// A run directory holds one run. An earlier run there is replaced (its files only, never the
/// user's) when it finished with the case.toml this run writes, since a run gives the same bits
/// every time; or with --force. Anything else is refused, naming the ways on: --resume only
/// where there is a checkpoint to continue from.
/// Returns the directory's lock, held from before anything in it is read.
std::unique_ptr<DirectoryLock> prepareRunDirectory(const std::filesystem::path& dir,
                                                   const Scene& sc, bool force) {
    std::error_code ec;
    if (std::filesystem::is_symlink(std::filesystem::symlink_status(dir, ec)) &&
        !std::filesystem::exists(dir, ec))
        throw IoError(fmt::format("-o {}: a symbolic link to {}, which does not exist; create it "
                                  "or give another -o",
                                  dir.string(), std::filesystem::read_symlink(dir, ec).string()));
    if (std::filesystem::exists(dir, ec) && !std::filesystem::is_directory(dir, ec))
        throw IoError(
            fmt::format("-o {}: exists and is not a directory; give another -o", dir.string()));
    std::filesystem::create_directories(dir);
    auto lock = std::make_unique<DirectoryLock>(dir, "run");
    const run::PreviousRun prev = run::readPreviousRun(dir);
    if (!prev.present)
        return lock;
    const bool finished = prev.status == "completed" || prev.status == "unstable";
    const bool same = prev.case_toml == sc.effective_toml;
    if (!force && !(finished && same)) {
        const bool resumable = prev.checkpoint && !finished;
        throw InputError(fmt::format(
            "{} holds {}{}; {}give another -o, or `--force` to replace it", dir.string(),
            describePrevious(prev),
            same || !prev.case_toml ? "" : " of another case or other settings",
            resumable
                ? fmt::format("continue it with `sphmovie run --resume {}`, or ", dir.string())
                : std::string()));
    }
    if (!force) // said even with -q: files are replaced
        std::fprintf(stderr,
                     "sphmovie: %s held a finished run of the same case and settings; replacing "
                     "it\n",
                     dir.string().c_str());
    run::removeRunFiles(dir);
    return lock;
}

/// The part of `run` and `run --resume` after the set-up: steps the driver, writes the
/// checkpoints and run.json, finishes the pictures; returns the exit code.
int execute(const RunOptions& opt, const Scene& sc, const std::filesystem::path& dir,
            run::RunDirectoryWriter& files, run::Driver& driver, Outputs& out,
            std::vector<Metrics> rows, const RunRecord& record) {
    const auto wall0 = Clock::now();
    const Simulation& sim = driver.simulation();
    Progress progress(!opt.quiet, sc.solver.time.end);
    StopSignals signals;
    CliSink sink(files, out, progress, signals, opt.quiet, sc, std::move(rows), record.prior(),
                 wall0);
    // The output thread's queued jobs refer to `sink`: on every way out of here (an exception
    // from the run included) they finish before it goes. Errors were reported already.
    struct DrainFirst {
        Outputs& out;
        ~DrainFirst() {
            try {
                out.drain();
            } catch (...) {
            }
        }
    } drain_first{out};
    RunState st("completed");
    st.sim = &sim;
    st.rows = &sink.rows();
    try {
        if (driver.run(sink) == run::RunOutcome::Interrupted)
            st.status = "interrupted";
    } catch (const InstabilityError& e) {
        st.status = "unstable";
        st.error = e.what();
    } catch (const std::exception& e) {
        // Disk full, a file that cannot be written, ...: said in run.json where it can still be
        // written, then reported as usual.
        progress.done();
        st.status = "failed";
        st.error = e.what();
        record.writeFailure(dir, sc, st);
        throw;
    }
    progress.done();
    st.resumable = st.status == "interrupted" && driver.relaxed() && sim.time() >= 0;
    if (st.resumable)
        sink.writeCheckpoint(sim);
    std::vector<std::filesystem::path> written;
    if (st.status != "unstable")
        written = out.finish(); // an interrupted run's movie plays, up to where it stopped
    else
        out.drain(); // the snapshots up to the failure
    out.restoreTeam();
    st.outputs = &out;
    st.files = &files;
    st.wall_s = std::chrono::duration<double>(Clock::now() - wall0).count();
    st.stop_signal = signals.received();
    const nlohmann::json j = record.json(sc, st);
    run::writeRunJson(dir, j);
    signals.keepToExit(); // the run is recorded: a signal from here on must not end it by force
    const run::RunFiles rf{dir};
    if (st.status == "completed") { // nothing left to resume
        std::error_code ec;
        std::filesystem::remove(rf.checkpoint(), ec);
    }

    if (st.status == "unstable")
        throw InstabilityError(st.error + fmt::format(" (metrics up to the failure are in {})",
                                                      rf.metricsCsv().string()));
    if (st.status == "interrupted") {
        std::fprintf(
            stderr, "\nsphmovie: interrupted at t = %.6g s (%s); %s\n", sim.time(),
            j["interrupted_by"].get<std::string>().c_str(),
            st.resumable
                ? fmt::format("continue with: sphmovie run --resume {}", dir.string()).c_str()
                : "stopped during the relaxation: run it again");
        return st.stop_signal == SIGTERM ? 143 : 130;
    }
    say(opt.quiet, fmt::format("  done: {} steps to t = {} s in {:.1f} s ({:.0f} steps/s); media "
                               "{:.0f}% of the wall time",
                               sim.steps(), sim.time(), st.wall_s, double(sim.steps()) / st.wall_s,
                               100.0 * j["media_fraction"].get<double>()));
    for (const auto& [name, v] : j["errors"].items())
        if (!v.is_null())
            say(opt.quiet, fmt::format("  {:<22} {:+.4f}   {}", name, v.get<double>(),
                                       j["error_meanings"][name].get<std::string>()));
    for (const auto& w : written)
        say(opt.quiet, "  wrote " + w.string());
    say(opt.quiet, "  wrote " + rf.metricsCsv().string() + ", " + rf.runJson().string() +
                       (sc.output.vtk ? ", " + rf.pvd().string() : std::string()));
    return 0;
}

void printHeader(const RunOptions& opt, const Scene& sc, const std::string& what) {
    const std::size_t nf = sc.n_fluid_particles, nb = sc.nBoundaryParticles();
    say(opt.quiet,
        fmt::format("sphmovie {}: {} '{}' ({})", kVersion, what, sc.name, sc.source.string()));
    std::string counts = fmt::format("  particles: {} fluid + {} boundary ({} wall, {} obstacle) "
                                     "= {}",
                                     nf, nb, sc.n_wall_particles, sc.n_obstacle_particles, nf + nb);
    if (sc.reference_particles > 0)
        counts += fmt::format("; {}: {} of which {} boundary",
                              sc.reference.empty() ? "reference" : sc.reference,
                              sc.reference_particles, sc.reference_boundary);
    say(opt.quiet, counts);
    say(opt.quiet,
        fmt::format("  dx = {} m, h = {:.4g} m, c0 = {:.3f} m/s, end = {} s, {} threads",
                    sc.solver.dx, sc.solver.h(), sc.solver.physics.c0, sc.solver.time.end,
                    std::min(omp_get_max_threads(), omp_get_thread_limit())));
}

int resumeCommand(const RunOptions& opt) {
    const std::filesystem::path& dir = opt.resume_dir;
    if (!opt.sets.empty() || !opt.quality.empty() || !opt.case_file.empty())
        throw InputError("--resume continues a run with its own settings: give no case file, "
                         "--set or --quality (start a new run for other settings)");
    if (!opt.out_dir.empty() || opt.force)
        throw InputError(fmt::format("--resume continues the run in {} itself: give no -o or "
                                     "--force (copy the directory first to continue a copy)",
                                     dir.string()));
    run::requireRunDirectory(dir);
    const DirectoryLock lock(dir, "run");
    const auto previous = run::readRunJson(dir);
    if (previous && previous->value("status", "") == "completed")
        throw InputError(fmt::format("{} holds a completed run: nothing to resume", dir.string()));
    const run::RunFiles rf{dir};
    const run::Checkpoint ck = run::readCheckpoint(rf.checkpoint());
    Scene sc = loadSceneFromString(run::readTextFile(rf.caseToml()), rf.caseToml().string());
    if (ck.case_sha256 != run::sha256Hex(sc.effective_toml))
        throw InputError(fmt::format("{} was written for other settings than {} holds; the run "
                                     "cannot be resumed (start it again with --force)",
                                     rf.checkpoint().string(), rf.caseToml().string()));
    // The files the run continues must be this run's, up to the checkpoint.
    if (previous && previous->contains("settings") &&
        (*previous)["settings"] != nlohmann::json::parse(sc.effective_json))
        throw IoError(fmt::format("{}: its settings are not those of {}; it does not belong with "
                                  "the checkpoint, so the run cannot be resumed (start it again "
                                  "with --force)",
                                  rf.runJson().string(), rf.caseToml().string()));
    run::checkResumeFiles(dir, sc, ck.state.time);
    printHeader(opt, sc, "resuming");
    say(opt.quiet, fmt::format("  from the checkpoint at t = {:.6g} s (step {})", ck.state.time,
                               ck.state.steps));
    std::vector<run::IndexEntry> kept;
    run::RunDirectoryWriter files(dir, sc, ck.state.time, kept);
    const RunRecord record(previous ? *previous : nlohmann::json::object(), ck.state.time, ck.cost);
    record.write(dir, sc, RunState("running"));
    tuneForOutputs(sc.output, true);
    Outputs out(dir, sc, governorMode(opt), schedulePeriod());
    const SmoothingKernel kernel{sc.solver.physics.kernel, sc.solver.h()};
    for (const run::IndexEntry& e : kept) // the pictures up to the checkpoint, once each
        out.post([&out, &dir, e, kernel] {
            out.media().add(run::readIndexedSnapshot(dir, e, kernel), e.frame, e.panel);
        });
    run::Driver driver(sc, std::move(sc.particles));
    driver.resumeFrom(ck.state);
    return execute(opt, sc, dir, files, driver, out, run::readMetricsRows(dir), record);
}

} // namespace

int runCommand(const RunOptions& opt) {
    if (opt.threads > 0)
        omp_set_num_threads(opt.threads);
    if (!opt.resume_dir.empty())
        return resumeCommand(opt);
    if (opt.case_file.empty())
        throw InputError("run needs a case file, e.g. sphmovie run cases/dam_break.toml (or "
                         "--resume RUN_DIR)");
    Scene sc = loadScene(opt.case_file, overridesOf(opt.sets, opt.quality));
    if (!opt.quiet)
        printNotes(sc);
    const std::filesystem::path dir =
        opt.out_dir.empty() ? "out" / std::filesystem::path(sc.name) : opt.out_dir;
    // Read before anything is removed: the case file may be in the earlier run's directory.
    const std::string case_text = run::readTextFile(opt.case_file);
    const RunRecord record(opt, sc, case_text);
    std::error_code ec;
    if (std::filesystem::equivalent(opt.case_file, run::RunFiles{dir}.caseToml(), ec) &&
        case_text != sc.effective_toml)
        throw InputError(fmt::format(
            "{} is the case.toml this run writes into {} (every setting, expanded): it would "
            "replace the case file; copy the case file elsewhere or give another -o",
            opt.case_file.string(), dir.string()));
    const auto lock = prepareRunDirectory(dir, sc, opt.force);
    run::RunDirectoryWriter files(dir, sc);
    record.write(dir, sc, RunState("running"));
    printHeader(opt, sc, "case");
    // The output thread first: it opens its GL context (Mesa's libraries) while this thread
    // opens FFmpeg's and sets the run up, rather than while the solver steps one thread short.
    // Its job reads sc.output, sc.render and sc.title; the driver takes sc.particles.
    tuneForOutputs(sc.output, true);
    Outputs out(dir, sc, governorMode(opt), schedulePeriod());
    if (sc.output.frame_interval > 0 && (sc.output.movie || sc.output.gif)) {
        try {
            media::loadCodecs();
        } catch (const std::exception& e) { // no FFmpeg: said in run.json too
            record.writeFailure(dir, sc, RunState("failed", e.what()));
            throw;
        }
    }
    run::Driver driver(sc, std::move(sc.particles)); // held once, by the simulation
    return execute(opt, sc, dir, files, driver, out, {}, record);
}

} // namespace sph::app
