# mlsph-run on a file that does not exist: exit code 2 and a message naming the file.
execute_process(COMMAND ${RUN} ${CASE} RESULT_VARIABLE rc ERROR_VARIABLE err TIMEOUT 30)
if(NOT rc EQUAL 2)
  message(FATAL_ERROR "expected exit code 2, got '${rc}': ${err}")
endif()
string(FIND "${err}" "no_such_case.toml" pos)
if(pos EQUAL -1)
  message(FATAL_ERROR "message does not name the file: ${err}")
endif()
