# sphmovie: the command-line app. Thin: it wires cases -> solver -> render/media.
add_executable(sphmovie main.cpp run_command.cpp output_sink.cpp diff_command.cpp
                        sweep_command.cpp subprocess.cpp output_worker.cpp completion.cpp)
target_link_libraries(sphmovie PRIVATE sph_run sph_cases sph_solver sph_render sph_media CLI11::CLI11
                      fmt::fmt nlohmann_json::nlohmann_json OpenSSL::Crypto sph_warnings)
target_compile_definitions(sphmovie PRIVATE SPH_VERSION="${PROJECT_VERSION}")
target_compile_definitions(sphmovie PRIVATE SPH_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data")
if(COMMAND sph_python_definitions)
    sph_python_definitions(sphmovie)
endif()
