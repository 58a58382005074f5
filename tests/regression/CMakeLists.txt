# Image and metrics regression tests (label "render"; see tests/regression/README.md): short
# coarse runs of both cases driven in-process, frames and metrics compared with the references
# in tests/reference/. UPDATE_REFERENCES=1 ctest -L render rewrites the references.
add_library(sph_regression_support STATIC regression.cpp)
target_include_directories(sph_regression_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sph_regression_support
    PUBLIC sph_run sph_cases sph_solver sph_render sph_media GTest::gtest
    PRIVATE fmt::fmt sph_warnings)
target_compile_definitions(sph_regression_support PRIVATE
    SPH_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    SPH_REFERENCE_DIR="${PROJECT_SOURCE_DIR}/tests/reference"
    # "beside the test output": actual and diff images of failures go to the build tree
    SPH_REGRESSION_OUT_DIR="${CMAKE_CURRENT_BINARY_DIR}/output")

sph_add_gtest(regression_tests LABEL render TIMEOUT 300
    SOURCES test_reference_images.cpp test_reference_metrics.cpp test_controls.cpp
            test_reference_check.cpp ${PROJECT_SOURCE_DIR}/app/diff_command.cpp
    LIBS sph_regression_support fmt::fmt)

# `sphmovie diff` through the real command line: exit codes 0 / 1 / 2 as main() maps them.
set(_ref ${PROJECT_SOURCE_DIR}/tests/reference)
sph_cli_test(DiffCli.SameImage render 0 "metric 0 "
             diff ${_ref}/dam_break_t0.30.png ${_ref}/dam_break_t0.30.png)
sph_cli_test(DiffCli.OtherFrame render 1 "images differ"
             diff ${_ref}/dam_break_t0.10.png ${_ref}/dam_break_t0.30.png
             --out ${CMAKE_CURRENT_BINARY_DIR}/output/cli_diff.png)
sph_cli_test(DiffCli.MissingFile render 2 "no such file"
             diff ${_ref}/dam_break_t0.30.png ${_ref}/no_such_image.png)
sph_cli_test(DiffCli.NotAPng render 2 "not a PNG"
             diff ${_ref}/dam_break_metrics.csv ${_ref}/dam_break_t0.30.png)
sph_cli_test(DiffCli.SizesDiffer render 2 "sizes differ"
             diff ${_ref}/dam_break_figure.png ${_ref}/dam_break_t0.30.png)
