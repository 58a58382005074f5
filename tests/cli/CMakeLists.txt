# `sphmovie run` through the real command line: what a user sees for bad input and for a run that
# goes unstable (exit codes as app/main.cpp maps them: 2 bad input, 3 unstable).
set(_case ${PROJECT_SOURCE_DIR}/cases/dam_break.toml)
set(_out ${CMAKE_CURRENT_BINARY_DIR}/output)
sph_cli_test(RunCli.MisspeltOverride unit 2 "did you mean 'physics.alpha'"
             run ${_case} -o ${_out}/misspelt --set physics.alpah=0.05)
sph_cli_test(RunCli.OutOfRange unit 2 "time.cfl = 5 is out of range"
             run ${_case} -o ${_out}/range --set time.cfl=5)
sph_cli_test(RunCli.MissingCase unit 2 "no such file"
             run ${_out}/no_such_case.toml)
sph_cli_test(RunCli.Help unit 0 "--set" run --help)
sph_cli_test(RunCli.Version unit 0 "sphmovie" --version)
# A run pushed far past its stable step (CFL 1.9, cold start) must stop with a diagnosis naming
# the step, time, particle and quantity, not write garbage frames.
sph_cli_test(RunCli.UnstableRunStopsWithDiagnosis validation 3 "unstable at step"
             run ${_case} -o ${_out}/unstable --force -q --set time.cfl=1.9 --set time.relax=0
             --set time.end=0.6 --set output.times=[] --set output.movie=false)

# `sphmovie sweep` end to end (local runs, restart, plan + GNU parallel + collect, unstable and
# missing runs, bad input); sweep.png/.pdf are required when a plotting Python was found.
if(SPH_PYTHON_EXECUTABLE)
    set(_plots 1)
else()
    set(_plots 0)
endif()
add_test(NAME SweepCli.EndToEnd
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/sweep_test.sh $<TARGET_FILE:sphmovie> ${_case}
                 ${_out}/sweep ${_plots})
set_tests_properties(SweepCli.EndToEnd PROPERTIES LABELS validation TIMEOUT 600)

# Interrupt (SIGINT, SIGTERM, SIGKILL) and resume, bitwise against an uninterrupted run; the
# movie of an interrupted run decodes (sph_probe_movie decodes every frame with libavcodec).
add_executable(sph_probe_movie probe_movie.cpp)
target_link_libraries(sph_probe_movie PRIVATE PkgConfig::LIBAV)
add_test(NAME ResumeCli.SignalsAndResume
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/resume_test.sh $<TARGET_FILE:sphmovie>
                 $<TARGET_FILE:sph_probe_movie> ${_case} ${_out}/resume)
set_tests_properties(ResumeCli.SignalsAndResume PROPERTIES LABELS validation TIMEOUT 600)

# The solver's team changed between steps (SPH_TEAM_SCHEDULE) gives the same bits as a fixed team.
add_test(NAME TeamSchedule.SameBits
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/team_schedule_test.sh $<TARGET_FILE:sphmovie> ${_case}
                 ${_out}/team_schedule)
set_tests_properties(TeamSchedule.SameBits PROPERTIES LABELS unit TIMEOUT 120)

# Hostile inputs (issue 9): a table of case files, --set values, PNGs, damaged run directories,
# usage errors, unwritable output locations and exhausted resources, each with its exit code and
# message (tests/cli/hostile_inputs.sh); bash completion; the progress line on a terminal.
add_test(NAME HostileInputs.Table
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/hostile_inputs.sh $<TARGET_FILE:sphmovie> ${_case}
                 ${_out}/hostile)
set_tests_properties(HostileInputs.Table PROPERTIES LABELS unit TIMEOUT 600)
add_test(NAME Completion.Bash
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/completion_test.sh $<TARGET_FILE:sphmovie>
                 ${_out}/completion)
set_tests_properties(Completion.Bash PROPERTIES LABELS unit TIMEOUT 120)
add_test(NAME Progress.Terminal
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/progress_test.sh $<TARGET_FILE:sphmovie> ${_case}
                 ${_out}/progress)
set_tests_properties(Progress.Terminal PROPERTIES LABELS unit TIMEOUT 120)
# FFmpeg is opened when a movie or GIF is made (media/src/av_api.hpp), not at start; without it,
# a run with a movie is refused with a clear error and a run without one runs.
add_test(NAME Startup.FFmpegOnlyWhenAMovieIsMade
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/ffmpeg_on_use_test.sh $<TARGET_FILE:sphmovie> ${_case}
                 ${_out}/startup)
set_tests_properties(Startup.FFmpegOnlyWhenAMovieIsMade PROPERTIES LABELS unit TIMEOUT 120)
add_test(NAME Startup.WithoutFFmpegAMovieIsAClearError
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/no_ffmpeg_test.sh $<TARGET_FILE:sphmovie> ${_case}
                 ${_out}/no_ffmpeg)
set_tests_properties(Startup.WithoutFFmpegAMovieIsAClearError
                     PROPERTIES LABELS unit TIMEOUT 120 SKIP_RETURN_CODE 77)
sph_cli_test(HelpCli.ListsCommandsAndExitCodes unit 0 "Exit codes:" help)
sph_cli_test(HelpCli.Command unit 0 "--threads" help run)
sph_cli_test(HelpCli.UnknownCommand unit 2 "sphmovie: error: unknown command 'rnu' (did you mean 'run'?)" rnu)
sph_cli_test(HelpCli.ParseErrorsHavePrefix unit 2 "sphmovie: error: sphmovie diff: b is required" diff a.png)

# Disk full on a small tmpfs (skipped where mounting is not allowed).
add_test(NAME DiskFullCli.WholeRecords
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/disk_full_test.sh $<TARGET_FILE:sphmovie> ${_case})
set_tests_properties(DiskFullCli.WholeRecords PROPERTIES LABELS unit TIMEOUT 120
                     SKIP_RETURN_CODE 77)

# scripts/setup.sh's package decisions against stub dpkg-query, apt-cache and apt-get: what the
# distribution offers is installed (and OSMesa then required of the build), what it lacks is
# skipped with a message, an up-to-date machine calls no apt.
add_test(NAME Setup.PackageDecisions
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/setup_test.sh ${PROJECT_SOURCE_DIR} ${_out}/setup)
set_tests_properties(Setup.PackageDecisions PROPERTIES LABELS unit TIMEOUT 120)
# .ci/run with stub stages: each runs in a clone of the committed HEAD in a 0700 temporary
# folder, which is removed at exit.
add_test(NAME Ci.RunsInAFreshClone
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/ci_run_test.sh ${PROJECT_SOURCE_DIR} ${_out}/ci_run)
set_tests_properties(Ci.RunsInAFreshClone PROPERTIES LABELS unit TIMEOUT 60)
# docs/CASE_KEYS.md is the key table as `sphmovie keys` prints it (scripts/case_keys.sh writes it).
add_test(NAME Docs.CaseKeysCurrent
         COMMAND ${PROJECT_SOURCE_DIR}/scripts/case_keys.sh --check $<TARGET_FILE:sphmovie>)
set_tests_properties(Docs.CaseKeysCurrent PROPERTIES LABELS unit TIMEOUT 30)

# `sphmovie compare` on draft dam breaks that differ in time.cfl, frame interval and end: the
# labels, the alignment on simulated time (compare.json), the movie's frame count, and the
# refusals (tests/cli/compare_test.sh).
add_test(NAME CompareCli.DraftRuns
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/compare_test.sh $<TARGET_FILE:sphmovie>
                 $<TARGET_FILE:sph_probe_movie> ${_case} ${PROJECT_SOURCE_DIR}/cases/bore.toml
                 ${_out}/compare)
set_tests_properties(CompareCli.DraftRuns PROPERTIES LABELS render TIMEOUT 300)

# `sphmovie diff --against`: a run's figure and decoded movie frames against a reference run or
# a folder of reference PNGs, the HTML report, --update and what it refuses to write into.
add_test(NAME DiffCli.AgainstReferences
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/diff_against_test.sh $<TARGET_FILE:sphmovie> ${_case}
                 ${_out}/diff_against)
set_tests_properties(DiffCli.AgainstReferences PROPERTIES LABELS render TIMEOUT 300)
