# sphmovie: the command-line app. Thin: it wires cases -> solver -> render/media.
add_executable(sphmovie main.cpp process_tuning.cpp cli_common.cpp run_command.cpp run_record.cpp
                        progress.cpp stop_signals.cpp outputs.cpp thread_governor.cpp output_worker.cpp output_sink.cpp
                        render_command.cpp compare_command.cpp report_command.cpp html.cpp
                        check_command.cpp diff_command.cpp diff_against.cpp diff_report.cpp
                        sweep_command.cpp
                        subprocess.cpp completion.cpp)
# The lock on a run or sweep directory (one process at a time there).
target_sources(sphmovie PRIVATE run_lock.cpp)
target_link_libraries(sphmovie PRIVATE sph_run sph_cases sph_solver sph_render sph_media CLI11::CLI11
                      fmt::fmt nlohmann_json::nlohmann_json sph_warnings)
target_compile_definitions(sphmovie PRIVATE SPH_VERSION="${PROJECT_VERSION}")
target_compile_definitions(sphmovie PRIVATE SPH_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data")
if(COMMAND sph_python_definitions)
    sph_python_definitions(sphmovie)
endif()
