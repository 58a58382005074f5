# sphmovie's Python package (pure Python: nothing to build). Included before app/ and tests/, so
# that they see SPH_PYTHON_EXECUTABLE, SPH_PYTHON_DIR and sph_python_definitions()
# (cmake/Python.cmake). Without a suitable Python the build still works; the package's test
# then fails, saying to run scripts/setup.sh.
include(${PROJECT_SOURCE_DIR}/cmake/Python.cmake)

if(NOT SPH_BUILD_TESTS)
    return()
endif()
# The top level enables testing after this directory; tests registered here need it already.
enable_testing()

# python_pytest (label python): pytest over python/tests with PYTHONPATH=python/. The suite also
# runs a tiny real case when the sphmovie binary exists (SPHMOVIE_BIN; the app target is
# defined after this directory, hence the generator expression). Without an interpreter that
# imports numpy, pandas, matplotlib and pytest the test fails with a message: it never passes
# silently.
add_test(NAME python_pytest
         COMMAND ${CMAKE_COMMAND}
                 "-DPYTHON=${SPH_PYTHON_EXECUTABLE}" "-DPYTHON_DIR=${SPH_PYTHON_DIR}"
                 "-DSPHMOVIE_BIN=$<$<TARGET_EXISTS:sphmovie>:$<TARGET_FILE:sphmovie>>"
                 "-DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}"
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/run_pytest.cmake)
set_tests_properties(python_pytest PROPERTIES LABELS python TIMEOUT 300)

# python_install (label python): `pip install --no-build-isolation --no-index` of python/ into a
# throwaway venv (--system-site-packages: Debian's setuptools, numpy, pandas, matplotlib), then
# an import of the installed copy. Offline; fails with a message when python3-venv is missing.
add_test(NAME python_install
         COMMAND ${CMAKE_COMMAND}
                 "-DPYTHON=${SPH_PYTHON_EXECUTABLE}" "-DPYTHON_DIR=${SPH_PYTHON_DIR}"
                 "-DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}"
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/install_test.cmake)
set_tests_properties(python_install PROPERTIES LABELS python TIMEOUT 300)
