# The Python side of sphmovie (python/: the `sphmovie` package, figures of runs and sweeps).
#
# Finds, at configure time, a Python 3 interpreter that can import numpy and matplotlib (Debian's
# python3-numpy and python3-matplotlib, which scripts/setup.sh installs). /usr/bin/python3 is
# tried first, then every python3 on PATH in order, because the first python3 on PATH may be
# another installation (pyenv, a virtualenv) without those modules. A value given with
# -DSPH_PYTHON_EXECUTABLE=... is tried before all of them.
#
# Sets (cache, so every directory sees them):
#   SPH_PYTHON_EXECUTABLE  the interpreter; empty when none can import numpy and matplotlib
#   SPH_PYTHON_DIR         the folder holding the package (PYTHONPATH entry): <source>/python
#   SPH_PYTHON_HAS_PYTEST  whether SPH_PYTHON_EXECUTABLE can import pytest
# and defines
#   sph_python_definitions(<target>)  adds the compile definitions
#       SPH_PYTHON_EXECUTABLE="..." and SPH_PYTHON_DIR="..." to <target> (PRIVATE), so C++ code
#       can run `SPH_PYTHON_EXECUTABLE -m sphmovie.plot ...` with PYTHONPATH=SPH_PYTHON_DIR;
#       SPH_PYTHON_EXECUTABLE is "" when no suitable interpreter was found.
#
# Include it wherever it is needed; it runs once per configure (include_guard).
include_guard(GLOBAL)

get_filename_component(_sph_python_dir "${CMAKE_CURRENT_LIST_DIR}/../python" ABSOLUTE)
set(SPH_PYTHON_DIR "${_sph_python_dir}" CACHE INTERNAL "sphmovie's Python package folder")

# Candidates in order: an explicit choice, /usr/bin/python3, then each python3 on PATH.
set(_sph_python_candidates "")
if(SPH_PYTHON_EXECUTABLE)
    list(APPEND _sph_python_candidates "${SPH_PYTHON_EXECUTABLE}")
endif()
list(APPEND _sph_python_candidates /usr/bin/python3)
if(CMAKE_HOST_WIN32)
    set(_sph_path "$ENV{PATH}")
else()
    string(REPLACE ":" ";" _sph_path "$ENV{PATH}")
endif()
foreach(_dir IN LISTS _sph_path)
    if(_dir AND EXISTS "${_dir}/python3" AND NOT IS_DIRECTORY "${_dir}/python3")
        list(APPEND _sph_python_candidates "${_dir}/python3")
    endif()
endforeach()
list(REMOVE_DUPLICATES _sph_python_candidates)

set(_sph_python "")
set(_sph_python_rejected "")
foreach(_cand IN LISTS _sph_python_candidates)
    execute_process(COMMAND "${_cand}" -c "import numpy, matplotlib"
                    RESULT_VARIABLE _rc OUTPUT_QUIET ERROR_QUIET TIMEOUT 60)
    if(_rc EQUAL 0)
        set(_sph_python "${_cand}")
        break()
    endif()
    list(APPEND _sph_python_rejected "${_cand}")
endforeach()

if(SPH_PYTHON_EXECUTABLE AND NOT _sph_python STREQUAL SPH_PYTHON_EXECUTABLE)
    if(_sph_python)
        set(_instead "using ${_sph_python} instead")
    else()
        set(_instead "and no other python3 can")
    endif()
    message(WARNING "SPH_PYTHON_EXECUTABLE=${SPH_PYTHON_EXECUTABLE} cannot import numpy and "
                    "matplotlib; ${_instead}")
endif()
set(SPH_PYTHON_EXECUTABLE "${_sph_python}" CACHE FILEPATH
    "Python 3 interpreter with numpy and matplotlib for sphmovie's Python package" FORCE)

if(SPH_PYTHON_EXECUTABLE)
    execute_process(COMMAND "${SPH_PYTHON_EXECUTABLE}" -c "import pytest"
                    RESULT_VARIABLE _rc OUTPUT_QUIET ERROR_QUIET TIMEOUT 60)
    if(_rc EQUAL 0)
        set(SPH_PYTHON_HAS_PYTEST ON CACHE INTERNAL "pytest importable")
    else()
        set(SPH_PYTHON_HAS_PYTEST OFF CACHE INTERNAL "pytest importable")
    endif()
    if(NOT _sph_python_reported STREQUAL SPH_PYTHON_EXECUTABLE)
        message(STATUS "Python for sphmovie's package: ${SPH_PYTHON_EXECUTABLE}"
                       " (pytest: ${SPH_PYTHON_HAS_PYTEST})")
        set(_sph_python_reported "${SPH_PYTHON_EXECUTABLE}" CACHE INTERNAL "")
    endif()
else()
    set(SPH_PYTHON_HAS_PYTEST OFF CACHE INTERNAL "pytest importable")
    set(_sph_python_reported "" CACHE INTERNAL "")
    if(_sph_python_rejected)
        list(JOIN _sph_python_rejected ", " _tried)
    else()
        set(_tried "no python3 found")
    endif()
    message(STATUS "Python for sphmovie's package: none (no interpreter could import numpy "
                   "and matplotlib; tried ${_tried}). Run scripts/setup.sh, which installs "
                   "python3-numpy, python3-pandas, python3-matplotlib and python3-pytest, or pass "
                   "-DSPH_PYTHON_EXECUTABLE=/path/to/python3.")
endif()

function(sph_python_definitions target)
    target_compile_definitions(${target} PRIVATE
        SPH_PYTHON_EXECUTABLE="${SPH_PYTHON_EXECUTABLE}" SPH_PYTHON_DIR="${SPH_PYTHON_DIR}")
endfunction()
