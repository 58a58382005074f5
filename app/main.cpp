// sphmovie command line: the only place that wires solver, cases, render and media together,
// and the only place that turns exceptions into messages and exit codes.
//   exit 0 success; 1 (diff) images differ; 2 bad input; 3 simulation unstable; 4 I/O error;
//   5 (sweep) some runs failed or are missing.
#include "diff_command.hpp"
#include "run_command.hpp"
#include "sph/error.hpp"
#include "sph/scene.hpp"
#include "sweep_command.hpp"

#include <CLI/CLI.hpp>
#include <cstdio>

#ifndef SPH_VERSION
#define SPH_VERSION "unknown"
#endif

int main(int argc, char** argv) {
    CLI::App app{"sphmovie: 2D free-surface SPH (Tang & Mao boundary force) rendered headless "
                 "into figures, PNG sequences and movies"};
    app.set_version_flag("--version", std::string("sphmovie ") + SPH_VERSION);
    app.require_subcommand(1);

    sph::app::RunOptions run;
    auto* run_cmd = app.add_subcommand("run", "simulate a case file and write its outputs");
    run_cmd->add_option("case", run.case_file, "case file (TOML), e.g. cases/dam_break.toml")
        ->required();
    run_cmd->add_option("-o,--out", run.out_dir, "output directory (default out/<case name>)");
    run_cmd->add_option("--set", run.sets,
                        "override a case key, e.g. --set physics.alpha=0.05 (repeatable)");
    run_cmd->add_flag("-q,--quiet", run.quiet, "no progress or summary");
    run_cmd->add_option("-j,--threads", run.threads, "OpenMP threads (default: all cores)");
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

    sph::app::DiffOptions dif;
    auto* diff_cmd = app.add_subcommand(
        "diff", "compare two PNG images (exit 0 same, 1 different, 2 bad input)");
    diff_cmd->footer(sph::app::diffHelp());
    diff_cmd->add_option("a", dif.a, "first PNG")->required();
    diff_cmd->add_option("b", dif.b, "second PNG")->required();
    diff_cmd->add_option("--threshold", dif.threshold, "largest metric that still counts as same");
    diff_cmd->add_option("--out", dif.out, "write a diff image here");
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
    sweep_cmd->add_option("--jobs", swp.jobs, "runs at once (default: cores / threads per run)");
    sweep_cmd->add_option("-j,--threads", swp.threads, "OpenMP threads per run (default 1)");
    sweep_cmd->add_option("-o,--out", swp.out_dir, "sweep directory (default out/sweep-<case>)");
    sweep_cmd->add_option("--plan", swp.plan_dir,
                          "write the plan into DIR (runs/, jobs.txt, sweep.slurm) and run nothing");
    sweep_cmd->add_option("--collect", swp.collect_dir,
                          "gather a sweep directory's finished runs into sweep.csv/.md/.png");
    sweep_cmd->add_flag("-q,--quiet", swp.quiet, "print only problems");

    sph::app::PlotOptions plt;
    auto* plot_cmd = app.add_subcommand(
        "plot", "plot a run's metrics against its references (Martin & Moyce, Stoker)");
    plot_cmd->add_option("run_dir", plt.run_dir, "a directory written by `sphmovie run`")
        ->required();
    plot_cmd->add_option("-o,--out", plt.out,
                         "output file(s), .png or .pdf (default RUN_DIR/metrics.png and .pdf)");

    auto* keys_cmd = app.add_subcommand("keys", "print every case-file key with its default");

    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        const int rc = app.exit(e);
        return rc == 0 ? 0 : 2;
    }
    try {
        if (*run_cmd)
            return sph::app::runCommand(run);
        if (*ren_cmd)
            return sph::app::renderCommand(ren);
        if (*diff_cmd)
            return sph::app::diffCommand(dif);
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
    } catch (const sph::InputError& e) {
        std::fprintf(stderr, "sphmovie: error: %s\n", e.what());
        return 2;
    } catch (const sph::InstabilityError& e) {
        std::fprintf(stderr, "\nsphmovie: simulation stopped: %s\n", e.what());
        return 3;
    } catch (const sph::IoError& e) {
        std::fprintf(stderr, "sphmovie: I/O error: %s\n", e.what());
        return 4;
    } catch (const sph::Error& e) {
        std::fprintf(stderr, "sphmovie: error: %s\n", e.what());
        return 1;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "sphmovie: internal error: %s\n", e.what());
        return 1;
    }
    return 0;
}
