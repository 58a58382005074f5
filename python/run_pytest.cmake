# Runs python/tests with pytest (ctest's python_pytest). Fails with a message naming the fix when
# the interpreter is missing or cannot import numpy, pandas, matplotlib or pytest.
#   cmake -DPYTHON=... -DPYTHON_DIR=<source>/python [-DSPHMOVIE_BIN=...] [-DWORK_DIR=...] -P run_pytest.cmake
string(CONCAT fix "run scripts/setup.sh (it installs python3, python3-numpy, python3-pandas, "
        "python3-matplotlib and python3-pytest and reconfigures the build), or configure with "
        "-DSPH_PYTHON_EXECUTABLE=/path/to/python3")
if(NOT PYTHON)
    message(FATAL_ERROR "python_pytest: no Python interpreter with numpy and matplotlib was "
                        "found when the build was configured; ${fix}")
endif()
execute_process(COMMAND "${PYTHON}" -c "import numpy, pandas, matplotlib, pytest"
                RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET)
if(NOT rc EQUAL 0)
    string(STRIP "${err}" err)
    string(REGEX REPLACE ".*\n" "" err "${err}")  # the last line of a traceback
    message(FATAL_ERROR "python_pytest: ${PYTHON} cannot import numpy, pandas, matplotlib and pytest "
                        "(${err}); ${fix}")
endif()

if(DEFINED ENV{PYTHONPATH} AND NOT "$ENV{PYTHONPATH}" STREQUAL "")
    set(ENV{PYTHONPATH} "${PYTHON_DIR}:$ENV{PYTHONPATH}")
else()
    set(ENV{PYTHONPATH} "${PYTHON_DIR}")
endif()
if(SPHMOVIE_BIN)
    set(ENV{SPHMOVIE_BIN} "${SPHMOVIE_BIN}")
endif()
set(extra "")
if(WORK_DIR)
    # keep byte code and pytest's temporary files in the build tree, not in the sources
    set(ENV{PYTHONPYCACHEPREFIX} "${WORK_DIR}/pycache")
    list(APPEND extra "--basetemp=${WORK_DIR}/pytest-tmp")
endif()
execute_process(COMMAND "${PYTHON}" -m pytest -q -p no:cacheprovider ${extra}
                        "${PYTHON_DIR}/tests"
                RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
    message(FATAL_ERROR "python_pytest: pytest failed (exit code ${rc})")
endif()
