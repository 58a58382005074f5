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
