#include "sweep_command.hpp"

#include "compare_command.hpp"
#include "run_lock.hpp"

#include "sph/error.hpp"
#include "sph/parallel.hpp"
#include "sph/run/run_directory.hpp"
#include "sph/run/sweep.hpp"
#include "subprocess.hpp"

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <fmt/format.h>
#include <map>
#include <memory>
#include <pthread.h>
#include <thread>

#ifndef SPH_DATA_DIR
#define SPH_DATA_DIR ""
#endif

namespace fs = std::filesystem;

namespace sph::app {
namespace {

using Clock = std::chrono::steady_clock;

// SIGINT and SIGTERM to the sweep are passed to its running runs (each in a process group of
// its own, so that a terminal's Ctrl-C reaches them once, through here): the first stops them
// at the end of a step with a checkpoint, as `run` does, and the sweep starts no more; a second
// stops them, and the sweep, at once.
constexpr auto kMaxChildren = static_cast<std::size_t>(sph::kMaxTeamSize); // --jobs' limit
std::atomic<pid_t> g_children[kMaxChildren];
volatile std::sig_atomic_t g_sweep_signal = 0;

extern "C" void onSweepSignal(int sig) {
    const int saved = errno;
    const bool second = g_sweep_signal != 0;
    g_sweep_signal = sig;
    for (auto& c : g_children)
        if (const pid_t pid = c.load(); pid > 0)
            ::kill(pid, sig);
    errno = saved;
    if (second) {
        std::signal(sig, SIG_DFL);
        std::raise(sig);
    }
}

/// The handlers above for its lifetime; the previous ones after.
class SweepSignals {
public:
    SweepSignals() {
        g_sweep_signal = 0;
        for (auto& c : g_children)
            c = 0;
        struct sigaction sa {};
        sa.sa_handler = onSweepSignal;
        sigemptyset(&sa.sa_mask);
        sigaction(SIGINT, &sa, &old_int_);
        sigaction(SIGTERM, &sa, &old_term_);
    }
    ~SweepSignals() {
        sigaction(SIGINT, &old_int_, nullptr);
        sigaction(SIGTERM, &old_term_, nullptr);
    }
    SweepSignals(const SweepSignals&) = delete;
    SweepSignals& operator=(const SweepSignals&) = delete;
    int received() const { return g_sweep_signal; }

private:
    struct sigaction old_int_ {
    }, old_term_{};
};

/// Starts run `r` of the plan as its own process (its job line, or with `resume` the command
/// that continues it from its checkpoint; output to the run's log.txt). With `slot`, the child
/// is recorded there for the signal handler, with the signals blocked until it is.
pid_t startRun(const fs::path& dir, const run::SweepPlan& plan, const run::PlannedRun& r,
               const fs::path& exe, bool resume = false, std::atomic<pid_t>* slot = nullptr) {
    const fs::path rd = dir / "runs" / r.id;
    // A stale run.json must not pass for this run's result if it dies early (a resumed run's
    // says "interrupted" and describes the part before the checkpoint).
    std::error_code ec;
    if (!resume)
        fs::remove(run::RunFiles{rd}.runJson(), ec);
    const auto args =
        resume ? run::resumeArguments(dir, plan, r, exe) : run::jobArguments(dir, plan, r, exe);
    if (!slot)
        return spawn(args, rd / "log.txt");
    sigset_t stop, old;
    sigemptyset(&stop);
    sigaddset(&stop, SIGINT);
    sigaddset(&stop, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &stop, &old);
    pid_t pid = -1;
    try {
        pid = spawn(args, rd / "log.txt", {}, true);
        *slot = pid;
    } catch (...) {
        pthread_sigmask(SIG_SETMASK, &old, nullptr);
        throw;
    }
    pthread_sigmask(SIG_SETMASK, &old, nullptr);
    return pid;
}

/// Runs the unfinished runs of the plan, `jobs` at once, printing a line per finished run; an
/// interrupted run continues from its checkpoint. Returns the signal that stopped the sweep
/// (its running runs stopped with checkpoints), or 0.
/// `why` follows the split on the first line (empty: the user's --jobs and -j).
int execute(const fs::path& dir, const run::SweepPlan& plan, int jobs, bool quiet,
            const std::string& why = {}) {
    const fs::path exe = selfExecutable();
    std::vector<const run::PlannedRun*> todo;
    std::size_t done_before = 0, resumable = 0;
    for (const auto& r : plan.runs) {
        if (run::runFinished(dir, r))
            ++done_before;
        else
            todo.push_back(&r);
    }
    std::vector<bool> resume(todo.size());
    for (std::size_t k = 0; k < todo.size(); ++k)
        resumable += (resume[k] = run::runResumable(dir, *todo[k]));
    if (!quiet)
        std::printf("sweep: %zu runs; %zu finished earlier (kept), %zu to run (%zu resumed from "
                    "their checkpoints), %d at once, %d thread(s) each%s\n",
                    plan.runs.size(), done_before, todo.size(), resumable, jobs, plan.threads,
                    why.c_str());
    std::fflush(stdout);
    const SweepSignals signals;
    std::map<pid_t, std::pair<const run::PlannedRun*, Clock::time_point>> running;
    std::map<pid_t, std::size_t> slots;
    std::vector<std::size_t> free_slots;
    for (std::size_t k = std::min<std::size_t>(kMaxChildren, std::size_t(jobs)); k-- > 0;)
        free_slots.push_back(k);
    std::size_t next = 0, finished = 0;
    double busy_s = 0;
    const auto t0 = Clock::now();
    while ((next < todo.size() && !signals.received()) || !running.empty()) {
        while (next < todo.size() && running.size() < std::size_t(jobs) && !signals.received() &&
               !free_slots.empty()) {
            const std::size_t k = next++;
            const std::size_t slot = free_slots.back();
            free_slots.pop_back();
            const pid_t pid = startRun(dir, plan, *todo[k], exe, resume[k], &g_children[slot]);
            running[pid] = {todo[k], Clock::now()};
            slots[pid] = slot;
        }
        if (running.empty())
            break;
        int code = 0;
        const pid_t pid = waitAny(code);
        const auto it = running.find(pid);
        if (it == running.end())
            continue;
        g_children[slots[pid]] = 0;
        free_slots.push_back(slots[pid]);
        slots.erase(pid);
        const auto [r, started] = it->second;
        running.erase(it);
        ++finished;
        const double took = std::chrono::duration<double>(Clock::now() - started).count();
        busy_s += took;
        const std::size_t left = todo.size() - finished;
        const double eta = busy_s / double(finished) * double(left) / double(jobs);
        const char* what = code == 0                    ? "completed"
                           : code == 3                  ? "unstable"
                           : code == 130 || code == 143 ? "interrupted"
                                                        : "FAILED";
        if (!quiet)
            std::printf("  [%zu/%zu] %s: %s in %.1f s (exit %d)   %zu left, ETA %.0f s\n",
                        done_before + finished, plan.runs.size(), r->id.c_str(), what, took, code,
                        left, eta);
        std::fflush(stdout);
    }
    if (!quiet && !todo.empty())
        std::printf("sweep: ran %zu runs in %.1f s\n", finished,
                    std::chrono::duration<double>(Clock::now() - t0).count());
    return signals.received();
}

/// Task `task` (1-based: SLURM's array index) of the plan in `dir`: its run, unless that run
/// finished earlier on its planned case, so that a plan submitted again runs only what is
/// missing. Exit 0 when the run finished (completed, or unstable: a result of the sweep), else
/// the run's own exit code.
int runTask(const fs::path& dir, int task, bool quiet) {
    const run::SweepPlan plan = run::readPlan(dir);
    if (task < 1 || std::size_t(task) > plan.runs.size())
        throw InputError(fmt::format("sweep --task {}: the plan in '{}' has runs 1 to {}", task,
                                     dir.string(), plan.runs.size()));
    const run::PlannedRun& r = plan.runs[std::size_t(task - 1)];
    if (run::runFinished(dir, r)) {
        if (!quiet)
            std::printf("sweep task %d: %s finished earlier (kept)\n", task, r.id.c_str());
        return 0;
    }
    std::fflush(stdout);
    const auto t0 = Clock::now();
    const pid_t pid = startRun(dir, plan, r, selfExecutable());
    int code = 0;
    while (waitAny(code) != pid) {
    }
    if (!quiet)
        std::printf("sweep task %d: %s %s in %.1f s (exit %d)\n", task, r.id.c_str(),
                    code == 0   ? "completed"
                    : code == 3 ? "unstable"
                                : "FAILED",
                    std::chrono::duration<double>(Clock::now() - t0).count(), code);
    return code == 3 ? 0 : code;
}

/// --montage: the sweep's finished runs side by side in DIR/montage/.
void montage(const fs::path& dir, const run::SweepPlan& plan, const run::SweepResult& res,
             const SweepOptions& opt) {
    CompareOptions c;
    for (const auto& row : res.rows)
        if (row.status == "completed" || row.status == "unstable")
            c.runs.push_back(dir / row.dir);
    if (c.runs.size() < 2) {
        std::fprintf(stderr,
                     "sphmovie: warning: --montage needs two or more finished runs (%zu "
                     "finished); no montage made\n",
                     c.runs.size());
        return;
    }
    c.out_dir = dir / "montage";
    for (const auto& v : plan.vary)
        c.keys_first.push_back(v.key);
    c.columns = opt.columns > 0 ? opt.columns : std::min<int>(4, int(c.runs.size()));
    c.quiet = opt.quiet;
    compareCommand(c);
}

int collectAndReport(const fs::path& dir, const run::SweepPlan& plan, const SweepOptions& opt) {
    const bool quiet = opt.quiet;
    const run::SweepResult res = run::collect(dir, plan);
    run::writeSweepTables(dir, plan, res);
    if (opt.montage)
        montage(dir, plan, res, opt);
    // Quiet: the files the plot writes are named below with the tables (and not under -q).
    const bool plotted = runPlot(
        {"sweep", (dir / "sweep.csv").string(), "--out", (dir / "sweep.png").string(), "--out",
         (dir / "sweep.pdf").string(), "--title", plan.case_file.filename().string(), "-q"});
    int bad = 0;
    for (const auto& row : res.rows)
        if (row.status != "completed" && row.status != "unstable") {
            ++bad;
            std::fprintf(stderr, "sphmovie: sweep run %s %s%s (%s)\n", row.run.c_str(),
                         row.status.c_str(),
                         row.diagnosis.empty() ? "" : (": " + row.diagnosis).c_str(),
                         (dir / row.dir).string().c_str());
        }
    if (!quiet) {
        for (const auto& c : res.convergence)
            std::printf("  %s\n", c.c_str());
        std::printf("  wrote %s, %s%s\n", (dir / "sweep.csv").string().c_str(),
                    (dir / "sweep.md").string().c_str(),
                    plotted ? fmt::format(", {}, {}", (dir / "sweep.png").string(),
                                          (dir / "sweep.pdf").string())
                                  .c_str()
                            : "");
    }
    return bad == 0 ? 0 : 5;
}

} // namespace

int sweepCommand(const SweepOptions& opt) {
    if (opt.task != 0) {
        if (opt.plan_dir.empty() || !opt.case_file.empty() || !opt.vary.empty())
            throw InputError(
                "sweep --task N runs a run of an existing plan: give --plan DIR and "
                "no case file or --vary, e.g. sphmovie sweep --plan out/plan --task 1");
        return runTask(opt.plan_dir, opt.task, opt.quiet);
    }
    if (!opt.collect_dir.empty()) {
        if (!opt.case_file.empty() || !opt.vary.empty() || !opt.plan_dir.empty() ||
            !opt.out_dir.empty() || !opt.sets.empty() || !opt.quality.empty())
            throw InputError("sweep --collect DIR reads the plan in DIR: give no case file, "
                             "--vary, --set, --quality, --plan or -o with it");
        const run::SweepPlan plan = run::readPlan(opt.collect_dir);
        const DirectoryLock lock(opt.collect_dir, "collect a sweep");
        return collectAndReport(opt.collect_dir, plan, opt);
    }
    if (opt.case_file.empty())
        throw InputError("sweep needs a case file (or --collect DIR), e.g. sphmovie sweep "
                         "cases/dam_break.toml --vary particles.dx=0.02,0.01 -o out/sweep");
    if (opt.threads < 0 || opt.threads > sph::kMaxTeamSize)
        throw InputError(fmt::format("sweep --threads {}: give 1 to {} OpenMP threads per run",
                                     opt.threads, sph::kMaxTeamSize));
    if (opt.jobs < 0 || opt.jobs > sph::kMaxTeamSize)
        throw InputError(fmt::format("sweep --jobs {}: give 1 to {} runs at once (0: cores / "
                                     "threads per run)",
                                     opt.jobs, sph::kMaxTeamSize));
    run::SweepPlan plan;
    plan.case_file = opt.case_file;
    plan.sets = opt.sets;
    if (opt.montage) // the montage's movie draws the runs' frame snapshots; a --set still wins
        plan.sets.insert(plan.sets.begin(), "output.movie=true");
    plan.quality = opt.quality;
    plan.zip = opt.zip;
    for (const auto& v : opt.vary)
        plan.vary.push_back(run::parseVary(v));
    plan.runs = run::expandRuns(plan.vary, plan.zip);
    // A plan for other machines (jobs.txt, sweep.slurm) runs each task on one thread unless -j
    // says otherwise; a local sweep shares this machine's cores.
    const int cores = int(std::max(1u, std::thread::hardware_concurrency()));
    const run::SweepSplit split =
        opt.plan_dir.empty() ? run::chooseSweepSplit(plan.runs.size(), cores, opt.jobs, opt.threads)
                             : run::SweepSplit{1, std::max(1, opt.threads), false};
    plan.threads = split.threads;
    if (!opt.plan_dir.empty() && !opt.out_dir.empty() && opt.plan_dir != opt.out_dir)
        throw InputError("sweep: give --plan DIR or -o DIR, not both");
    const fs::path dir = !opt.plan_dir.empty() ? opt.plan_dir
                         : !opt.out_dir.empty()
                             ? opt.out_dir
                             : fs::path("out") / ("sweep-" + opt.case_file.stem().string());
    const bool made = !fs::exists(dir);
    fs::create_directories(dir);
    auto lock = std::make_unique<DirectoryLock>(dir, "sweep");
    try {
        run::writePlan(dir, plan, selfExecutable());
    } catch (const InputError&) { // a run's case is refused before anything is written
        lock.reset();
        std::error_code ec;
        if (made)
            fs::remove(dir, ec);
        throw;
    }
    if (!opt.plan_dir.empty()) {
        const auto q = [&](const char* file) {
            return run::shellQuote((file ? dir / file : dir).string());
        };
        if (!opt.quiet)
            std::printf("sweep plan of %zu runs in %s:\n  jobs.txt     one command per run, e.g.\n"
                        "               parallel --jobs 2 < %s\n"
                        "               parallel --sshloginfile HOSTS < %s\n"
                        "  sweep.slurm  sbatch %s\n"
                        "then: sphmovie sweep --collect %s\n",
                        plan.runs.size(), dir.string().c_str(), q("jobs.txt").c_str(),
                        q("jobs.txt").c_str(), q("sweep.slurm").c_str(), q(nullptr).c_str());
        return 0;
    }
    const std::string why =
        split.chosen ? fmt::format(" (chosen for {} cores: separate runs share them better than "
                                   "threads within a run; --jobs and -j choose otherwise)",
                                   cores)
                     : std::string();
    const int sig = execute(dir, plan, split.jobs, opt.quiet, why);
    SweepOptions after = opt;
    after.montage = opt.montage && !sig; // a stopped sweep is not drawn on
    const int rc = collectAndReport(dir, plan, after);
    if (!sig)
        return rc;
    std::fflush(stdout);
    std::fprintf(stderr,
                 "sphmovie: sweep interrupted by %s: its running runs stopped with checkpoints; "
                 "the same sweep command again continues them\n",
                 sig == SIGTERM ? "SIGTERM" : "SIGINT");
    return sig == SIGTERM ? 143 : 130;
}

int plotCommand(const PlotOptions& opt) {
    run::requireRunDirectory(opt.run_dir);
    if (opt.bore_profile && opt.gauges)
        throw InputError("plot: --bore-profile and --gauges are two plots; give one of them");
    std::vector<fs::path> out = opt.out;
    const run::RunFiles rf{opt.run_dir};
    if (opt.gauges && !fs::is_regular_file(rf.gaugesCsv()))
        throw InputError(fmt::format("plot --gauges: {} has no gauges.csv (its case has no "
                                     "[[gauge]] entries)",
                                     opt.run_dir.string()));
    if (out.empty() && opt.gauges)
        out = {rf.gaugesPlot("png"), rf.gaugesPlot("pdf")};
    else if (out.empty())
        out = {rf.plot(opt.bore_profile, "png"), rf.plot(opt.bore_profile, "pdf")};
    std::vector<std::string> args =
        opt.gauges         ? std::vector<std::string>{"gauges", "-q", opt.run_dir.string()}
        : opt.bore_profile ? std::vector<std::string>{"bore-profile", "-q", opt.run_dir.string()}
                           : std::vector<std::string>{"run", "-q", opt.run_dir.string()};
    // The reference data: the source tree's while it is there, else the package's own default.
    std::error_code ec;
    if (!opt.gauges && !opt.bore_profile && fs::is_directory(SPH_DATA_DIR, ec)) {
        args.push_back("--data");
        args.push_back(SPH_DATA_DIR);
    }
    for (const auto& o : out) {
        args.push_back("--out");
        args.push_back(o.string());
    }
    switch (plotProcess(args)) {
    case 0:
        break;
    case 2: // the plot script said why, on the line above
        throw InputError(fmt::format("plot {}: no plot made: the plot script refused its input "
                                     "(see the message above)",
                                     opt.run_dir.string()));
    case 4:
        throw IoError(fmt::format("plot {}: no plot made: a file could not be read or written "
                                  "(see the message above)",
                                  opt.run_dir.string()));
    default:
        throw Error(fmt::format("plot {}: no plot made (see the message above; set "
                                "SPHMOVIE_PYTHON to a Python with numpy, pandas and matplotlib)",
                                opt.run_dir.string()));
    }
    for (const auto& o : out)
        std::printf("  wrote %s\n", o.string().c_str());
    return 0;
}

} // namespace sph::app
