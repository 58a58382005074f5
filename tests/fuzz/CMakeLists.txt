# Fuzz targets (issue 9): the readers of hostile input, each an LLVMFuzzerTestOneInput in
# fuzz_<name>.cpp, seeded from corpus/<name>/, with the inputs that once found a bug kept in
# regressions/<name>/ (README.md: how to run, how to keep a finding).
#  - Every build with tests: fuzz_<name>_replay (the target with replay_main.cpp, any compiler)
#    feeds each seed and regression input to the target once: ctest Fuzz.<name>.Replay (unit).
#  - SPH_BUILD_FUZZ=ON (clang, SPH_SANITIZE with fuzzer-no-link): fuzz_<name>, the libFuzzer
#    binary, as scripts/ci_sanitize.sh builds and runs it.
set(_fuzz_targets case_loader snapshot run_index checkpoint)
set(_fuzz_libs_case_loader sph_cases PkgConfig::TOMLPP)
set(_fuzz_libs_snapshot sph_run)
set(_fuzz_libs_run_index sph_run)
set(_fuzz_libs_checkpoint sph_run)
if(TARGET sph_media)
    list(APPEND _fuzz_targets png)
    set(_fuzz_libs_png sph_media)
endif()

if(SPH_BUILD_FUZZ)
    if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
        message(FATAL_ERROR "SPH_BUILD_FUZZ needs clang for libFuzzer "
                            "(configure with -DCMAKE_CXX_COMPILER=clang++)")
    endif()
    if(NOT SPH_SANITIZE MATCHES "fuzzer-no-link")
        message(FATAL_ERROR "SPH_BUILD_FUZZ: add fuzzer-no-link to SPH_SANITIZE (e.g. "
                            "-DSPH_SANITIZE=address,undefined,fuzzer-no-link), so that the "
                            "libraries carry the coverage libFuzzer follows")
    endif()
endif()

# The case loader's budget counts particles with the loader's geometry builders (cases/src).
set(_fuzz_includes_case_loader ${PROJECT_SOURCE_DIR}/cases/src)

foreach(t IN LISTS _fuzz_targets)
    if(SPH_BUILD_TESTS)
        add_executable(fuzz_${t}_replay fuzz_${t}.cpp replay_main.cpp)
        target_link_libraries(fuzz_${t}_replay PRIVATE ${_fuzz_libs_${t}} sph_warnings)
        target_include_directories(fuzz_${t}_replay PRIVATE ${_fuzz_includes_${t}})
        add_test(NAME Fuzz.${t}.Replay
                 COMMAND fuzz_${t}_replay ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${t}
                         ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${t})
        set_tests_properties(Fuzz.${t}.Replay PROPERTIES LABELS unit TIMEOUT 120)
    endif()
    if(SPH_BUILD_FUZZ)
        add_executable(fuzz_${t} fuzz_${t}.cpp)
        target_link_libraries(fuzz_${t} PRIVATE ${_fuzz_libs_${t}} sph_warnings)
        target_include_directories(fuzz_${t} PRIVATE ${_fuzz_includes_${t}})
        target_compile_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
        target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
    endif()
endforeach()
