sph_add_gtest(unit_tests LABEL unit
    SOURCES test_kernel.cpp test_neighbours.cpp test_physics.cpp test_integrator.cpp
            test_cases.cpp test_snapshot_io.cpp test_analytic.cpp test_optional_terms.cpp
            test_sweep.cpp test_pair_terms.cpp test_wall_terms.cpp test_checkpoint.cpp test_vtk.cpp
            test_append_file.cpp
            test_metrics.cpp test_shifting.cpp test_fluid_rates.cpp test_motion.cpp test_gauges.cpp
            test_fluid_polygon.cpp test_gauge_output.cpp
            test_case_gauges.cpp test_settings.cpp test_compare.cpp test_moving_walls.cpp
            test_pair_loops.cpp
            test_fluid_order.cpp
            test_thread_governor.cpp ${PROJECT_SOURCE_DIR}/app/thread_governor.cpp
    LIBS sph_run sph_cases sph_solver ZLIB::ZLIB PkgConfig::TOMLPP hdf5::hdf5) # ZLIB: test_vtk inflates the arrays itself; HDF5: test_snapshot_io edits an H5Part file
# test_fluid_polygon and test_settings read the loader's own builders and key table (cases/src,
# whose headers include toml++).
target_include_directories(unit_tests PRIVATE ${PROJECT_SOURCE_DIR}/cases/src)
# test_pair_loops chooses the fluid pair loop (solver/src/fluid_pairs.hpp).
target_include_directories(unit_tests PRIVATE ${PROJECT_SOURCE_DIR}/solver/src)
# test_thread_governor tests the app's team policy (app/thread_governor.cpp, no OpenMP in it).
target_include_directories(unit_tests PRIVATE ${PROJECT_SOURCE_DIR}/app)
