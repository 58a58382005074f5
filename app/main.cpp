// sphmovie command line: the commands and their options, and the only place that turns
// exceptions into messages and exit codes (kExitCodes below, also printed by `sphmovie help`).
// Every error is one line "sphmovie: error: ..." on stderr.
#include "check_command.hpp"
#include "compare_command.hpp"
#include "completion.hpp"
#include "diff_against.hpp"
#include "diff_command.hpp"
#include "process_tuning.hpp"
#include "render_command.hpp"
#include "report_command.hpp"
#include "run_command.hpp"
#include "sph/error.hpp"
#include "sph/media/png.hpp"
#include "sph/openmp_spinning.hpp"
#include "sph/parallel.hpp"
#include "sph/scene.hpp"
#include "sweep_command.hpp"
#include "version.hpp"

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fmt/format.h>
#include <new>
#include <string_view>
#include <system_error>
#include <unistd.h>

namespace {

// Exit codes: each means one thing.
constexpr int kExitDiffer = 1;    // `diff` only: the images differ
constexpr int kExitUsage = 2;     // bad input: command line, case file, --set, input image
constexpr int kExitUnstable = 3;  // the simulation went unstable
constexpr int kExitIo = 4;        // a file-system or I/O fault (the path and the fix are named)
constexpr int kExitResources = 6; // out of memory or threads
constexpr int kExitInternal = 70; // a bug, or a broken installation (EX_SOFTWARE)
constexpr int kMaxThreads =
    sph::kMaxTeamSize; // -j/--threads limit, checked before anything is written

const std::string kExitCodes = fmt::format(
    "Exit codes:\n"
    "  0   success\n"
    "  {}   images differ (diff only)\n"
    "  {}   bad input or usage: command line, case file, --set value, input image\n"
    "  {}   the simulation went unstable (step, time, particle and quantity are named)\n"
    "  {}   file-system or I/O fault: an output location that cannot be written, a damaged run\n"
    "      directory or snapshot (the path and the fix are named)\n"
    "  5   some runs of a sweep failed or are missing (sweep only)\n"
    "  {}   out of resources: memory, or threads that could not be started\n"
    "  {}  internal error or incomplete installation: a bug in sphmovie (please report it), or\n"
    "      no headless OpenGL context (EGL, OSMesa) or font (the message says which)\n"
    "  130, 143  interrupted by SIGINT (Ctrl-C) or SIGTERM\n"
    "Limits: -j/--threads and --jobs 1..{}; case files 1 MiB, regular files only; PNG images\n"
    "{} million pixels (checked from the header, before decoding); snapshots are checked\n"
    "against their file size and for finite values and known particle kinds.",
    kExitDiffer, kExitUsage, kExitUnstable, kExitIo, kExitResources, kExitInternal, kMaxThreads,
    sph::media::kMaxPngPixels / 1'000'000);

int fail(int code, const std::string& message) {
    std::fflush(stdout);
    std::fprintf(stderr, "sphmovie: error: %s\n", message.c_str());
    return code;
}

/// `rc`, once stdout is flushed: output lost to a full or closed stdout is an I/O fault (exit 4),
/// unless the command failed already (its own error stands).
int flushed(int rc) {
    if (std::fflush(stdout) == 0 && !std::ferror(stdout))
        return rc;
    if (rc != 0 && rc != kExitDiffer)
        return rc;
    // The write that failed may have been an earlier one, its errno gone: one more byte says why.
    const int err = ::write(STDOUT_FILENO, "\n", 1) < 0 ? errno : 0;
    std::fprintf(stderr,
                 "sphmovie: error: cannot write the output to standard output (%s); "
                 "redirect it to a file or device that can take it\n",
                 err ? std::strerror(err) : "write error");
    return kExitIo;
}

// libgomp ends the process with exit(1) when it cannot start a thread (after printing "libgomp:
// Thread creation failed: ..."), so that failure never reaches a catch. An exit(1) while a
// command runs is turned into the resources code here (any other exit status passes through);
// main's own return clears the flag first.
bool g_running = false;
void exitGuard(int status, void*) {
    if (!g_running || status != EXIT_FAILURE)
        return;
    std::fflush(stdout);
    std::fprintf(stderr, "sphmovie: error: out of resources: a library ended the program (see "
                         "above; e.g. OpenMP could not start its threads): use fewer "
                         "-j/--threads, or raise the process or memory limit (ulimit -u, -v)\n");
    std::fflush(stderr);
    _exit(kExitResources);
}

/// What to do about a file-system fault, by its error code.
std::string fixFor(const std::error_code& ec) {
    switch (ec.value()) {
    case ENOTDIR:
        return "a part of the path is a file, not a directory: choose another -o/--out";
    case EEXIST:
        return "it exists and is not a directory: choose another -o/--out";
    case EACCES:
    case EPERM:
        return "no permission to write there: choose a directory you can write (-o/--out) or "
               "change its permissions";
    case EROFS:
        return "the file system is read-only: choose -o/--out on a writable one";
    case ENOSPC:
    case EDQUOT:
        return "the disk (or quota) is full: free some space or write elsewhere";
    case ENOENT:
        return "a directory on the way does not exist or cannot be created there: check the "
               "path";
    case ENAMETOOLONG:
        return "the path is too long: choose a shorter one";
    default:
        return "check the path";
    }
}

std::string describe(const std::filesystem::filesystem_error& e) {
    // what() is "filesystem error: cannot create directories: Not a directory [path]".
    std::string op = e.what();
    if (const auto p = op.find("filesystem error: "); p == 0)
        op = op.substr(18);
    if (const auto p = op.find(':'); p != std::string::npos)
        op = op.substr(0, p);
    std::string where = e.path1().string();
    if (!e.path2().empty())
        where += "' -> '" + e.path2().string();
    return fmt::format("'{}': {} ({}); {}", where, e.code().message(), op, fixFor(e.code()));
}

/// An internal error's message without C++ type or function names ("std::...", "vector::...").
std::string plain(const std::exception& e) {
    std::string_view w = e.what();
    if (w.starts_with("[json.exception.") && w.find("] ") != std::string_view::npos)
        w.remove_prefix(w.find("] ") + 2); // nlohmann::json's "[json.exception.type.NNN] "
    if (w.find("::") != std::string_view::npos || w.starts_with("std") || w.empty())
        return "an unexpected condition in the program";
    return std::string(w);
}

/// Runs the chosen command and maps what it throws to an exit code.
template <class F> int guarded(F&& command) {
    g_running = true;
    try {
        const int rc = command();
        g_running = false;
        return rc;
    } catch (const sph::InputError& e) {
        g_running = false;
        return fail(kExitUsage, e.what());
    } catch (const sph::InstabilityError& e) {
        g_running = false;
        return fail(kExitUnstable, std::string("simulation stopped: ") + e.what());
    } catch (const sph::IoError& e) {
        g_running = false;
        return fail(kExitIo, e.what());
    } catch (const std::filesystem::filesystem_error& e) {
        g_running = false;
        return fail(kExitIo, describe(e));
    } catch (const std::bad_alloc&) {
        g_running = false;
        return fail(kExitResources, "out of memory: choose a coarser particles.dx, a smaller "
                                    "image or domain, or raise the memory limit (ulimit -v)");
    } catch (const std::length_error&) {
        g_running = false;
        return fail(kExitResources, "a size too large to allocate: choose a coarser "
                                    "particles.dx, a smaller image or domain");
    } catch (const std::system_error& e) {
        g_running = false;
        const auto c = e.code();
        if (c == std::errc::resource_unavailable_try_again || c == std::errc::not_enough_memory ||
            c == std::errc::too_many_files_open)
            return fail(kExitResources, fmt::format("out of resources: {}: use fewer "
                                                    "-j/--threads or --jobs, or raise the "
                                                    "process limits (ulimit)",
                                                    c.message()));
        return fail(kExitIo, fmt::format("{}; check the paths and the disk", c.message()));
    } catch (const sph::Error& e) {
        g_running = false;
        return fail(kExitInternal, e.what()); // GL context, fonts, or a broken invariant
    } catch (const std::exception& e) {
        g_running = false;
        return fail(kExitInternal, "internal error: " + plain(e));
    } catch (...) {
        g_running = false;
        return fail(kExitInternal, "internal error: an unexpected condition in the program");
    }
}

std::vector<std::string_view> views(const std::vector<std::string>& v) {
    return {v.begin(), v.end()};
}

std::vector<const CLI::App*> commandsOf(const CLI::App& app) {
    return app.get_subcommands([](const CLI::App* a) { return !a->get_name().empty(); });
}

std::string commandList(const CLI::App& app) {
    std::string s;
    for (const CLI::App* c : commandsOf(app))
        s += (s.empty() ? "" : ", ") + c->get_name();
    return s;
}

const CLI::App* findCommand(const CLI::App& app, std::string_view name) {
    for (const CLI::App* c : commandsOf(app))
        if (c->get_name() == name)
            return c;
    return nullptr;
}

std::string unknownCommand(const CLI::App& app, const std::string& word) {
    std::vector<std::string> names;
    for (const CLI::App* c : commandsOf(app))
        names.push_back(c->get_name());
    const std::string near = sph::nearestName(word, views(names));
    return fmt::format("unknown command '{}'{}; commands: {} (see 'sphmovie help')", word,
                       near.empty() ? "" : fmt::format(" (did you mean '{}'?)", near),
                       commandList(app));
}

/// The option names of a command ("-o", "--out", ...) with the global ones.
std::vector<std::string> optionNames(const CLI::App& cmd) {
    std::vector<std::string> names;
    for (const CLI::Option* o : cmd.get_options()) {
        for (const auto& s : o->get_snames())
            names.push_back("-" + s);
        for (const auto& l : o->get_lnames())
            names.push_back("--" + l);
    }
    return names;
}

bool looksNumeric(const std::string& s) {
    char* end = nullptr;
    std::strtod(s.c_str(), &end);
    return end && *end == '\0' && end != s.c_str();
}

/// The first argument of `args` that looks like an option but is not one of `cmd`'s, with a
/// suggestion; "" when every option is known.
std::string unknownOption(const CLI::App& cmd, const std::vector<std::string>& args,
                          const std::string& command) {
    const std::vector<std::string> names = optionNames(cmd);
    for (const std::string& a : args) {
        if (a == "--")
            break;
        if (a.size() < 2 || a[0] != '-' || looksNumeric(a))
            continue;
        std::string name = a.substr(0, a.find('='));
        if (name.size() > 2 && name[1] != '-')
            name = name.substr(0, 2); // -j4, -qo DIR: the first short option
        if (std::find(names.begin(), names.end(), name) != names.end())
            continue;
        // Compared without the dashes, so that "--bogus" is not "near" every short option.
        std::vector<std::string> bare;
        std::string list;
        for (const auto& n : names) {
            bare.push_back(n.substr(n.find_first_not_of('-')));
            if (n.starts_with("--"))
                list += (list.empty() ? "" : ", ") + n;
        }
        const std::string near = sph::nearestName(
            name.substr(std::min(name.find_first_not_of('-'), name.size())), views(bare));
        std::string suggestion;
        for (const auto& n : names)
            if (!near.empty() && n.substr(n.find_first_not_of('-')) == near)
                suggestion = fmt::format(" (did you mean '{}'?)", n);
        const auto space = command.find(' ');
        return fmt::format("unknown option '{}' for '{}'{}; its options: {} (see 'sphmovie "
                           "help{}')",
                           name, command, suggestion, list,
                           space == std::string::npos ? "" : command.substr(space));
    }
    return {};
}

/// A parse error as one line, with a suggestion for an unknown option.
std::string usageMessage(const CLI::App& app, const CLI::ParseError& e, int argc, char** argv) {
    std::vector<std::string> args(argv + 1, argv + argc);
    const CLI::App* cmd = nullptr;
    std::size_t at = 0;
    for (; at < args.size(); ++at)
        if ((cmd = findCommand(app, args[at])))
            break;
    if (!cmd) {
        const std::string global = unknownOption(app, args, "sphmovie");
        if (!global.empty())
            return global;
        return fmt::format("a command is required: sphmovie COMMAND [ARGS]; commands: {} (see "
                           "'sphmovie help')",
                           commandList(app));
    }
    const std::string name = "sphmovie " + cmd->get_name();
    const std::string unknown =
        unknownOption(*cmd, {args.begin() + long(at) + 1, args.end()}, name);
    if (!unknown.empty())
        return unknown;
    std::string what = e.what();
    if (!what.empty())
        what[0] = static_cast<char>(std::tolower(static_cast<unsigned char>(what[0])));
    return fmt::format("{}: {} (see 'sphmovie help {}')", name, what, cmd->get_name());
}

/// OMP_NUM_THREADS is the thread count when -j is not given: the same limit applies.
void checkThreadEnvironment() {
    const char* env = std::getenv("OMP_NUM_THREADS");
    if (!env || !*env)
        return;
    char* end = nullptr;
    const long n = std::strtol(env, &end, 10);
    if (end == env || n < 1 || n > kMaxThreads || (*end != '\0' && *end != ','))
        throw sph::InputError(fmt::format("OMP_NUM_THREADS={}: must be a thread count in 1..{} "
                                          "(or give -j/--threads)",
                                          env, kMaxThreads));
}

CLI::Validator threadCount() {
    return CLI::Validator(
        [](std::string& s) -> std::string {
            char* end = nullptr;
            errno = 0;
            const long n = std::strtol(s.c_str(), &end, 10);
            if (end == s.c_str() || *end != '\0' || errno == ERANGE || n < 1 || n > kMaxThreads)
                return fmt::format("{} is not a count in 1..{} (the documented limit)", s,
                                   kMaxThreads);
            return {};
        },
        fmt::format("1..{}", kMaxThreads));
}

} // namespace

int main(int argc, char** argv) {
    sph::boundOpenMpSpinning(argv);
    on_exit(exitGuard, nullptr);
    CLI::App app{"sphmovie: 2D free-surface SPH (Tang & Mao boundary force) rendered headless "
                 "into figures, PNG sequences and movies",
                 "sphmovie"};
    app.set_version_flag("--version", std::string("sphmovie ") + sph::app::kVersion);
    app.require_subcommand(1);
    app.footer(kExitCodes);

    sph::app::RunOptions run;
    auto* run_cmd = app.add_subcommand("run", "simulate a case file and write its outputs");
    run_cmd->add_option("case", run.case_file,
                        "case file (TOML), e.g. cases/dam_break.toml (none with --resume)");
    run_cmd->add_option("--resume", run.resume_dir,
                        "continue an interrupted run from its checkpoint, bitwise as if it had "
                        "not stopped");
    run_cmd->add_flag("--force", run.force,
                      "replace another run in the output directory (a finished run of the same "
                      "case and settings is replaced without it)");
    run_cmd->add_option("-o,--out", run.out_dir, "output directory (default out/<case name>)");
    run_cmd->add_option("--set", run.sets,
                        "override a case key, e.g. --set physics.alpha=0.05 (repeatable)");
    run_cmd->add_flag("-q,--quiet", run.quiet, "no progress or summary");
    run_cmd
        ->add_option("-j,--threads", run.threads,
                     fmt::format("OpenMP threads, 1..{} (default: all cores)", kMaxThreads))
        ->check(threadCount());
    run_cmd->add_flag("--fixed-threads", run.fixed_threads,
                      "step on all -j threads throughout (for benchmarks); by default the solver "
                      "steps with fewer while that is faster, e.g. when other processes take "
                      "the cores");
    const std::string quality_help =
        "quality preset: draft (dx 0.02 m), paper (dx 0.01 m), fine (dx 0.005 m); "
        "an explicit --set wins";
    run_cmd->add_option("--quality", run.quality, quality_help);

    sph::app::RenderOptions ren;
    auto* ren_cmd = app.add_subcommand(
        "render", "remake frames, movie and figure from a run's stored snapshots");
    ren_cmd->add_option("run_dir", ren.run_dir, "a directory written by `sphmovie run`")
        ->required();
    ren_cmd->add_option("-o,--out", ren.out_dir, "where to write (default: the run directory)");
    ren_cmd->add_option("--set", ren.sets,
                        "override a key, e.g. --set render.colormap=grey (repeatable)");
    ren_cmd->add_flag("-q,--quiet", ren.quiet, "no summary");
    ren_cmd->add_flag("--force", ren.force,
                      "draw into an -o directory that holds another run (its pictures are "
                      "replaced, its other files stay)");

    sph::app::CompareOptions cmp;
    auto* cmp_cmd = app.add_subcommand(
        "compare", "finished runs side by side from their snapshots: a movie, a figure sheet "
                   "and a PNG per output time, labelled with what differs");
    cmp_cmd->add_option("runs", cmp.runs, "two or more directories written by `sphmovie run`")
        ->required();
    cmp_cmd->add_option("-o,--out", cmp.out_dir, "where to write (a new directory)")->required();
    cmp_cmd->add_option("--columns", cmp.columns, "panels per row (default: all runs in one row)")
        ->check(CLI::Range(1, 64));
    cmp_cmd->add_flag("-q,--quiet", cmp.quiet, "no summary");

    sph::app::ReportOptions rep;
    auto* rep_cmd = app.add_subcommand(
        "report", "a static HTML page of a run or a sweep: DIR/report/index.html with its "
                  "assets (opens from the file system, can be zipped)");
    rep_cmd->add_option("dir", rep.dir, "a run directory or a sweep directory")->required();
    rep_cmd->add_flag("-q,--quiet", rep.quiet, "no summary");

    sph::app::DiffOptions dif;
    sph::app::DiffAgainstOptions dag;
    std::string dif_threshold, dif_frames;
    auto* diff_cmd = app.add_subcommand(
        "diff", "compare two PNG images, or a run with its references (exit 0 same, 1 "
                "different, 2 bad input)");
    diff_cmd->footer(sph::app::diffHelp());
    diff_cmd->add_option("a", dif.a, "first PNG, or with --against the run directory to test");
    diff_cmd->add_option("b", dif.b, "second PNG");
    auto* dif_threshold_opt =
        diff_cmd
            ->add_option("--threshold", dif_threshold, "largest metric that still counts as same")
            ->type_name("0..1");
    diff_cmd->add_option("--out", dif.out,
                         "write a diff image here (with --against: the report folder, default "
                         "RUN/diff-report)");
    diff_cmd
        ->add_option("--against", dag.reference,
                     "compare the run's figure and movie frames with this reference run "
                     "or folder of PNGs")
        ->type_name("REF");
    auto* dif_frames_opt =
        diff_cmd
            ->add_option("--frames", dif_frames,
                         "with --against: only the movie frames at these times (s), e.g. 0.1,0.3")
            ->type_name("T1,T2,...");
    diff_cmd->add_flag("--update", dag.update,
                       "with --against: write the run's images into the reference folder");
    diff_cmd->add_flag("--force", dag.force,
                       "with --update: write into a folder that --update did not make");
    diff_cmd->add_flag("-q,--quiet", dif.quiet, "print nothing, only the exit code");

    std::string check_case;
    std::vector<std::string> check_sets;
    auto* check_cmd =
        app.add_subcommand("check", "validate a case file (and overrides) without running it");
    check_cmd->add_option("case", check_case, "case file (TOML)")->required();
    check_cmd->add_option("--set", check_sets, "override a case key (repeatable)");
    std::string check_quality;
    check_cmd->add_option("--quality", check_quality, quality_help);

    sph::app::SweepOptions swp;
    auto* sweep_cmd = app.add_subcommand(
        "sweep", "run a case for every combination of varied keys; tabulate and plot cost "
                 "against error (exit 5: some runs failed)");
    sweep_cmd->add_option("case", swp.case_file, "case file (TOML)");
    sweep_cmd->add_option("--vary", swp.vary,
                          "KEY=V1,V2,... a case key and its values (repeatable; every "
                          "combination runs)");
    sweep_cmd->add_flag("--zip", swp.zip, "pair the --vary lists instead of combining them");
    sweep_cmd->add_option("--set", swp.sets, "override a case key in every run (repeatable)");
    sweep_cmd->add_option("--quality", swp.quality, quality_help);
    sweep_cmd
        ->add_option("--jobs", swp.jobs,
                     fmt::format("runs at once, 1..{} (default: with -j, cores / threads per run; "
                                 "without, as many as there are cores and runs)",
                                 kMaxThreads))
        ->check(threadCount());
    sweep_cmd
        ->add_option("-j,--threads", swp.threads,
                     fmt::format("OpenMP threads per run, 1..{} (default: the cores shared "
                                 "among the runs at once; 1 in a --plan)",
                                 kMaxThreads))
        ->check(threadCount());
    sweep_cmd->add_option("-o,--out", swp.out_dir, "sweep directory (default out/sweep-<case>)");
    sweep_cmd->add_option("--plan", swp.plan_dir,
                          "write the plan into DIR (runs/, jobs.txt, sweep.slurm) and run nothing");
    sweep_cmd->add_option("--collect", swp.collect_dir,
                          "gather a sweep directory's finished runs into sweep.csv/.md/.png");
    sweep_cmd
        ->add_option("--task", swp.task,
                     "with --plan DIR: run the plan's N-th run (1-based, as sweep.slurm's array "
                     "task N does) unless it has finished")
        ->check(CLI::Range(1, 1 << 30));
    sweep_cmd->add_flag("--montage", swp.montage,
                        "then the finished runs side by side into DIR/montage/ (as `compare`: "
                        "movie, sheet, a PNG per output time); each run keeps its movie");
    sweep_cmd->add_option("--columns", swp.columns, "the montage's panels per row (default 4)")
        ->check(CLI::Range(1, 64));
    sweep_cmd->add_flag("-q,--quiet", swp.quiet, "print only problems");

    sph::app::PlotOptions plt;
    auto* plot_cmd = app.add_subcommand(
        "plot", "plot a run's metrics against its references (Martin & Moyce, Stoker)");
    plot_cmd->add_option("run_dir", plt.run_dir, "a directory written by `sphmovie run`")
        ->required();
    plot_cmd->add_option(
        "-o,--out", plt.out,
        "output file(s): .png, .pdf, .svg, .svgz, .eps or .ps (default RUN_DIR/metrics.png "
        "and .pdf)");
    plot_cmd->add_flag("--bore-profile", plt.bore_profile,
                       "a bore run: its surface h(x) against Stoker's profile at the early "
                       "snapshots and its intermediate depth against Stoker's h2 (default "
                       "RUN_DIR/bore_profile.png and .pdf)");
    plot_cmd->add_flag("--gauges", plt.gauges,
                       "the run's gauges.csv against time, one panel per gauge kind (default "
                       "RUN_DIR/gauges.png and .pdf)");

    auto* keys_cmd = app.add_subcommand("keys", "print every case-file key with its default");

    std::string help_topic;
    auto* help_cmd = app.add_subcommand("help", "describe sphmovie or one command: help [COMMAND]");
    help_cmd->add_option("command", help_topic, "a command, e.g. run");

    std::string shell;
    auto* completion_cmd = app.add_subcommand(
        "completion", "print a shell completion script: completion bash (its header says how "
                      "to install it)");
    completion_cmd->add_option("shell", shell, "the shell (bash)")->required();

    // A misspelt command is reported as such (CLI11 would say "a subcommand is required").
    if (argc > 1 && argv[1][0] != '-' && !findCommand(app, argv[1]))
        return fail(kExitUsage, unknownCommand(app, argv[1]));
    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp&) {
        std::printf("%s", app.help().c_str());
        return flushed(0);
    } catch (const CLI::CallForAllHelp&) {
        std::printf("%s", app.help("", CLI::AppFormatMode::All).c_str());
        return flushed(0);
    } catch (const CLI::CallForVersion&) {
        std::printf("sphmovie %s\n", sph::app::kVersion);
        return flushed(0);
    } catch (const CLI::ParseError& e) {
        return fail(kExitUsage, usageMessage(app, e, argc, argv));
    }
    return flushed(guarded([&]() -> int {
        if ((*run_cmd && run.threads == 0) || *sweep_cmd || *check_cmd || *ren_cmd)
            checkThreadEnvironment();
        if (*run_cmd)
            return sph::app::runCommand(run);
        if (*ren_cmd)
            return sph::app::renderCommand(ren);
        if (*rep_cmd)
            return sph::app::reportCommand(rep);
        if (*cmp_cmd)
            return sph::app::compareCommand(cmp);
        if (*diff_cmd) {
            std::optional<double> threshold;
            if (dif_threshold_opt->count() > 0)
                threshold = sph::app::parseThreshold(dif_threshold);
            if (!dag.reference.empty() || diff_cmd->count("--against") > 0) {
                if (dif.a.empty() || !dif.b.empty())
                    throw sph::InputError("sphmovie diff --against REF RUN: give the reference "
                                          "(a run or a folder of PNGs) and one run directory");
                dag.run = dif.a;
                dag.threshold = threshold;
                dag.out = dif.out;
                dag.quiet = dif.quiet;
                if (dif_frames_opt->count() > 0)
                    dag.frames = sph::app::parseFrameTimes(dif_frames);
                return sph::app::diffAgainstCommand(dag);
            }
            if (dif_frames_opt->count() > 0 || dag.update || dag.force)
                throw sph::InputError("sphmovie diff: --frames, --update and --force go with "
                                      "--against REF RUN");
            if (dif.a.empty() || dif.b.empty())
                throw sph::InputError("sphmovie diff: b is required: diff A.png B.png, or diff "
                                      "--against REF RUN for a run and its references");
            dif.threshold = threshold;
            return sph::app::diffCommand(dif);
        }
        if (*check_cmd)
            return sph::app::checkCommand(check_case, check_sets, check_quality);
        if (*sweep_cmd)
            return sph::app::sweepCommand(swp);
        if (*plot_cmd)
            return sph::app::plotCommand(plt);
        if (*keys_cmd) {
            std::printf("%s", sph::caseKeyReference().c_str());
            return 0;
        }
        if (*help_cmd) {
            if (help_topic.empty()) { // app.help() would describe the parsed `help` command
                std::printf("%s", app.get_formatter()
                                      ->make_help(&app, "sphmovie", CLI::AppFormatMode::Normal)
                                      .c_str());
                return 0;
            }
            const CLI::App* topic = findCommand(app, help_topic);
            if (!topic)
                throw sph::InputError(unknownCommand(app, help_topic));
            std::printf("%s", topic->help("sphmovie").c_str());
            return 0;
        }
        if (*completion_cmd) {
            if (shell != "bash")
                throw sph::InputError(fmt::format("completion {}: only bash is supported "
                                                  "(sphmovie completion bash)",
                                                  shell));
            std::printf("%s", sph::app::bashCompletion(app, sph::app::kVersion).c_str());
            return 0;
        }
        return 0;
    }));
}
