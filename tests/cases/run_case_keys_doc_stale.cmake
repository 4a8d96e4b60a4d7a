# scripts/case-keys-doc fails, naming the table, on a copy of docs/case-files.md whose
# [particles] table says "spacing > 0" no more; --write then makes the copy pass again.
# -DRUN=mlsph-run -DSCRIPT=scripts/case-keys-doc -DDOC=docs/case-files.md -DWORK=dir
file(READ ${DOC} text)
set(row "| `spacing` | float | > 0 |")
string(FIND "${text}" "${row}" at)
if(at EQUAL -1)
  message(FATAL_ERROR "${DOC} has no row '${row}' to change")
endif()
string(REPLACE "${row}" "| `spacing` | float | >= 0 |" text "${text}")
file(MAKE_DIRECTORY ${WORK})
file(WRITE ${WORK}/case-files.md "${text}")
execute_process(COMMAND /usr/bin/python3 ${SCRIPT} ${RUN} ${WORK}/case-files.md
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 1 OR NOT out MATCHES "the table of \\[particles\\] differs")
  message(FATAL_ERROR "expected exit 1 naming [particles], got ${rc}: ${out}${err}")
endif()
execute_process(COMMAND /usr/bin/python3 ${SCRIPT} ${RUN} ${WORK}/case-files.md --write
  RESULT_VARIABLE rc_write)
execute_process(COMMAND /usr/bin/python3 ${SCRIPT} ${RUN} ${WORK}/case-files.md
  RESULT_VARIABLE rc_again OUTPUT_VARIABLE out_again)
if(NOT rc_write EQUAL 0 OR NOT rc_again EQUAL 0)
  message(FATAL_ERROR "--write did not mend the copy (${rc_write}, ${rc_again}): ${out_again}")
endif()
file(READ ${WORK}/case-files.md mended)
file(READ ${DOC} original)
if(NOT mended STREQUAL original)
  message(FATAL_ERROR "--write changed more than the stale row")
endif()
