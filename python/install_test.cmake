# ctest python_install: the package installs offline into a throwaway virtual environment and
# imports from there. `python3 -m venv --system-site-packages` (Debian's python3-venv) sees
# Debian's numpy, pandas, matplotlib and setuptools; `pip install --no-build-isolation
# --no-index` builds with that setuptools and never touches the network.
#   cmake -DPYTHON=... -DPYTHON_DIR=<source>/python -DWORK_DIR=<dir> -P install_test.cmake
string(CONCAT fix "run scripts/setup.sh (it installs python3-venv, python3-setuptools, "
       "python3-numpy, python3-pandas and python3-matplotlib)")
if(NOT PYTHON)
    message(FATAL_ERROR "python_install: no Python interpreter with numpy and matplotlib was "
                        "found when the build was configured; ${fix}")
endif()
set(venv "${WORK_DIR}/install-venv")
file(REMOVE_RECURSE "${venv}")
execute_process(COMMAND "${PYTHON}" -m venv --system-site-packages "${venv}"
                RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET)
if(NOT rc EQUAL 0)
    message(FATAL_ERROR "python_install: ${PYTHON} -m venv failed (${err}); ${fix}")
endif()
# a copy of the sources, so that the build's egg-info and build/ stay out of the source tree
set(src "${WORK_DIR}/install-src")
file(REMOVE_RECURSE "${src}")
file(MAKE_DIRECTORY "${src}")
file(COPY "${PYTHON_DIR}/pyproject.toml" "${PYTHON_DIR}/sphmovie" DESTINATION "${src}"
     PATTERN "__pycache__" EXCLUDE)
set(ENV{PIP_DISABLE_PIP_VERSION_CHECK} 1)
set(ENV{PYTHONPATH} "")
execute_process(COMMAND "${venv}/bin/python" -m pip install --no-build-isolation --no-index -q
                        "${src}"
                WORKING_DIRECTORY "${WORK_DIR}" RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
    message(FATAL_ERROR "python_install: pip install --no-build-isolation failed (exit ${rc}); ${fix}")
endif()
# import from outside any source tree; the installed copy, not python/, must be the one found
execute_process(COMMAND "${venv}/bin/python" -c
    "import sys, sphmovie, pandas; from sphmovie import read_run, read_snapshot, plot_run; \
assert sphmovie.__file__.startswith(sys.prefix), sphmovie.__file__; \
print('sphmovie', sphmovie.__version__, 'from', sphmovie.__file__)"
    WORKING_DIRECTORY "${venv}" RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
    message(FATAL_ERROR "python_install: the installed package does not import (exit ${rc})")
endif()
file(REMOVE_RECURSE "${venv}" "${src}")
