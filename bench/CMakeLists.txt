# Google Benchmark programs (not run by ctest): bench_solver (steps per second, layout) and
# bench_render (frame drawing, PNG, video).
add_executable(bench_solver bench_solver.cpp)
target_link_libraries(bench_solver PRIVATE sph_run sph_cases sph_solver benchmark::benchmark sph_warnings)
target_compile_definitions(bench_solver PRIVATE SPH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# BM_PairLoop chooses the fluid pair loop (solver/src/fluid_pairs.hpp).
target_include_directories(bench_solver PRIVATE ${PROJECT_SOURCE_DIR}/solver/src)
if(SPH_BUILD_RENDER)
    add_subdirectory(render)
endif()
# host_probe (no Google Benchmark): the machine's state in well under a second, printed by the
# bench scripts beside their timings (docs/PERFORMANCE.md "How to measure").
add_executable(host_probe host_probe.cpp)
target_link_libraries(host_probe PRIVATE sph_common OpenMP::OpenMP_CXX sph_warnings)
if(SPH_BUILD_TESTS)
    # Every field present and positive with a tiny budget; the values themselves are not judged.
    add_test(NAME HostProbe.JsonFields
             COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:host_probe>
                     -P ${CMAKE_CURRENT_SOURCE_DIR}/check_host_probe.cmake)
    set_tests_properties(HostProbe.JsonFields PROPERTIES LABELS unit TIMEOUT 60)
endif()
