# Installs the build tree into PREFIX, then configures, builds and runs tests/consumer against it.
file(REMOVE_RECURSE ${WORK}/prefix ${WORK}/build)
execute_process(COMMAND ${CMAKE_COMMAND} --install ${BINARY_DIR} --prefix ${PREFIX}
  RESULT_VARIABLE rc)
if(rc)
  message(FATAL_ERROR "cmake --install failed (${rc})")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} -S ${SOURCE_DIR}/tests/consumer -B ${WORK}/build
  -G ${GENERATOR} -DCMAKE_PREFIX_PATH=${PREFIX} -DCMAKE_BUILD_TYPE=Release RESULT_VARIABLE rc)
if(rc)
  message(FATAL_ERROR "configuring the consumer against the installed package failed (${rc})")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} --build ${WORK}/build RESULT_VARIABLE rc)
if(rc)
  message(FATAL_ERROR "building the consumer failed (${rc})")
endif()
execute_process(COMMAND ${WORK}/build/consumer RESULT_VARIABLE rc)
if(rc)
  message(FATAL_ERROR "the consumer program failed (${rc})")
endif()
# The installed command line runs from the prefix: it finds the installed library (RUNPATH), and
# a dry run of a shipped case reads it and builds its scene.
execute_process(COMMAND ${PREFIX}/bin/mlsph-run --version RESULT_VARIABLE rc OUTPUT_VARIABLE out
  ERROR_VARIABLE err)
if(rc)
  message(FATAL_ERROR "the installed mlsph-run --version failed (${rc}): ${out}${err}")
endif()
execute_process(COMMAND ${PREFIX}/bin/mlsph-run ${SOURCE_DIR}/cases/hydrostatic.toml --dry-run
  -o ${WORK}/dry-run RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(rc)
  message(FATAL_ERROR "the installed mlsph-run --dry-run failed (${rc}): ${out}${err}")
endif()
