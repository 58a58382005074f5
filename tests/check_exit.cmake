# Runs EXE with ARGS (a ;-list) and checks its exit code is EXPECT and that its output (stdout
# and stderr) contains TEXT. Used by sph_cli_test (tests/CMakeLists.txt).
file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/output)
execute_process(COMMAND ${EXE} ${ARGS} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
message("${EXE} ${ARGS}\nexit ${rc}\n${out}${err}")
if(NOT rc EQUAL EXPECT)
    message(FATAL_ERROR "expected exit code ${EXPECT}, got ${rc}")
endif()
string(FIND "${out}${err}" "${TEXT}" pos)
if(pos EQUAL -1)
    message(FATAL_ERROR "expected the output to contain '${TEXT}'")
endif()
