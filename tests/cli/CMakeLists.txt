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
             run ${_case} -o ${_out}/unstable -q --set time.cfl=1.9 --set time.relax=0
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
set_tests_properties(SweepCli.EndToEnd PROPERTIES LABELS unit TIMEOUT 300)
