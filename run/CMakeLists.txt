# sph_run: the one run driver (Scene -> relaxation -> output schedule -> step loop, reported to a
# sink) and the run directory's files (snapshots and their index, VTK, metrics.csv, run.json),
# written and read here only. No GL, PNG or video: render/ and media/ are wired in app/.
add_library(sph_run STATIC src/driver.cpp src/run_directory.cpp src/snapshot_io.cpp)
target_include_directories(sph_run PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(sph_run PUBLIC sph_cases sph_solver sph_common nlohmann_json::nlohmann_json
                      PRIVATE fmt::fmt sph_warnings)
