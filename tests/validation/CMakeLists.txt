# The validation cases of scripts/validate (docs/validation.md), each as two ctests:
#  - validation_quick.CASE (default suite): the coarse, short variant, with limits that catch a
#    broken solver (each case's module in scripts/validation/ says how they were set);
#  - validation.CASE (label "validation", excluded from the default presets): the full variant
#    against its target; run with `ctest --preset validation` or `scripts/validate --check`.
# Both rerun their cases (--force) so that a rebuilt solver is never checked on old output.
# A case whose reference data is missing (a clone without ../shared/data, no --data and no
# MLSPH_REFERENCE_DATA) makes scripts/validate exit 77, which ctest reports as skipped.
set(VALIDATE ${PROJECT_SOURCE_DIR}/scripts/validate)
set(RUN $<TARGET_FILE:mlsph-run>)
foreach(c damfront hydrostatic dambreak2fluid ellipticaldrop taylorgreen poiseuille buchner
    rayleightaylor)
  add_test(NAME validation_quick.${c}
    COMMAND /usr/bin/python3 ${VALIDATE} ${c} --quick --check --force --no-report
      --binary ${RUN} --out ${CMAKE_CURRENT_BINARY_DIR}/quick)
  set_tests_properties(validation_quick.${c} PROPERTIES LABELS "case" TIMEOUT ${MLSPH_TIMEOUT_600}
    SKIP_RETURN_CODE 77)
  add_test(NAME validation.${c}
    COMMAND /usr/bin/python3 ${VALIDATE} ${c} --check --force --no-report
      --binary ${RUN} --out ${CMAKE_CURRENT_BINARY_DIR}/full)
  set_tests_properties(validation.${c} PROPERTIES LABELS "validation" TIMEOUT 86400
    SKIP_RETURN_CODE 77)
endforeach()

# The report's own logic (scripts/validation/report.py), on synthetic sections.
add_test(NAME validation_report COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_report.py)
set_tests_properties(validation_report PROPERTIES LABELS "case")

# scripts/bench-peers' own logic (the dam-break patch, the two errors, its refusals), without the
# network and without PySPH; it times nothing.
add_test(NAME bench_peers COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_bench_peers.py)
set_tests_properties(bench_peers PROPERTIES LABELS "case" TIMEOUT ${MLSPH_TIMEOUT_120})
