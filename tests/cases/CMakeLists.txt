# Whole-program tests: mlsph-run on real case files.
set(RUN $<TARGET_FILE:mlsph-run>)

# Every bad case file gives its message and exit code 2, before any work.
file(GLOB bad_cases CONFIGURE_DEPENDS
  ${PROJECT_SOURCE_DIR}/tests/data/cases_bad/*.toml
  ${PROJECT_SOURCE_DIR}/tests/data/cases_bad_scene/*.toml)
foreach(c ${bad_cases})
  get_filename_component(name ${c} NAME_WE)
  add_test(NAME cli_bad_case.${name}
    COMMAND ${CMAKE_COMMAND} -DRUN=${RUN} -DCASE=${c} -P ${CMAKE_CURRENT_SOURCE_DIR}/run_bad_case.cmake)
  set_tests_properties(cli_bad_case.${name} PROPERTIES LABELS "cli" TIMEOUT ${MLSPH_TIMEOUT_120})
endforeach()

add_test(NAME cli_help COMMAND ${RUN} --help)
add_test(NAME cli_version COMMAND ${RUN} --version)
set_tests_properties(cli_version PROPERTIES PASS_REGULAR_EXPRESSION "mlsph-run ${PROJECT_VERSION}")
add_test(NAME cli_missing_file COMMAND ${CMAKE_COMMAND} -DRUN=${RUN}
  -DCASE=${CMAKE_CURRENT_SOURCE_DIR}/no_such_case.toml -P ${CMAKE_CURRENT_SOURCE_DIR}/run_missing_case.cmake)

# Dry runs of every shipped case: they validate and build their scenes.
file(GLOB shipped_cases CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/cases/*.toml)
foreach(c ${shipped_cases})
  get_filename_component(name ${c} NAME_WE)
  add_test(NAME case_dry_run.${name} COMMAND ${RUN} ${c} --dry-run -o ${CMAKE_CURRENT_BINARY_DIR}/dry/${name})
  set_tests_properties(case_dry_run.${name} PROPERTIES LABELS "cli" TIMEOUT ${MLSPH_TIMEOUT_120}
    PASS_REGULAR_EXPRESSION "estimated steps")
endforeach()

# Warnings for the tank's open sides (no wall, not periodic) in the dry run: a 3D tank with z up
# whose top (+y), which the fluid fills up to, and floor (back, -z), which gravity points through,
# are open; and none for the headline case (its open top is far above the fluid).
add_test(NAME cli_open_sides_warnings
  COMMAND ${RUN} ${PROJECT_SOURCE_DIR}/tests/data/cases_good/open_sides_3d.toml --dry-run
    -o ${CMAKE_CURRENT_BINARY_DIR}/dry/open_sides_3d)
set_tests_properties(cli_open_sides_warnings PROPERTIES LABELS "cli" TIMEOUT ${MLSPH_TIMEOUT_120}
  PASS_REGULAR_EXPRESSION
    "warning: fluid 'water' touches the open side top \\(\\+y\\).*warning: fluid 'water' touches the open side back \\(-z\\).*warning: gravity points out of the tank through the open side back \\(-z\\)"
  FAIL_REGULAR_EXPRESSION "open side (left|right|bottom|front)")
add_test(NAME cli_open_sides_no_warning.dambreak2fluid
  COMMAND ${RUN} ${PROJECT_SOURCE_DIR}/cases/dambreak2fluid.toml --dry-run
    -o ${CMAKE_CURRENT_BINARY_DIR}/dry/dambreak2fluid_sides)
set_tests_properties(cli_open_sides_no_warning.dambreak2fluid PROPERTIES LABELS "cli"
  TIMEOUT ${MLSPH_TIMEOUT_120} PASS_REGULAR_EXPRESSION "estimated steps" FAIL_REGULAR_EXPRESSION "warning:")

# summary.json is valid JSON with a quote, a backslash and a tab in the output directory's name.
if(EXISTS /usr/bin/python3)
  add_test(NAME cli_summary_json_escaping
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_summary_json.py --run ${RUN}
      --case ${PROJECT_SOURCE_DIR}/cases/dambreak2fluid.toml --out ${CMAKE_CURRENT_BINARY_DIR}/summary_json)
  set_tests_properties(cli_summary_json_escaping PROPERTIES LABELS "cli" TIMEOUT ${MLSPH_TIMEOUT_120})
endif()

# The headline case at a coarse resolution, to its end time, and the small 3D dam break; their
# output is then opened with real readers.
find_package(Python3 COMPONENTS Interpreter)
add_test(NAME case_dambreak2fluid_coarse
  COMMAND ${RUN} ${PROJECT_SOURCE_DIR}/cases/dambreak2fluid.toml -o ${CMAKE_CURRENT_BINARY_DIR}/dambreak2fluid_coarse
    --progress lines --set particles.spacing=0.08 --set output.interval=0.25)
set_tests_properties(case_dambreak2fluid_coarse PROPERTIES LABELS "case" TIMEOUT ${MLSPH_TIMEOUT_600}
  FIXTURES_SETUP dambreak2fluid_output)
add_test(NAME case_dambreak3d
  COMMAND ${RUN} ${PROJECT_SOURCE_DIR}/cases/dambreak3d.toml -o ${CMAKE_CURRENT_BINARY_DIR}/dambreak3d --progress lines)
set_tests_properties(case_dambreak3d PROPERTIES LABELS "case" TIMEOUT ${MLSPH_TIMEOUT_600} FIXTURES_SETUP dambreak3d_output)

# Checks of the run's summary and time series (mass per fluid, energy, particles lost).
if(EXISTS /usr/bin/python3)
  add_test(NAME case_dambreak2fluid_coarse_checks
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_case_run.py
      ${CMAKE_CURRENT_BINARY_DIR}/dambreak2fluid_coarse dambreak2fluid --fluids A B --end 3.0)
  set_tests_properties(case_dambreak2fluid_coarse_checks PROPERTIES LABELS "case"
    FIXTURES_REQUIRED dambreak2fluid_output)
  add_test(NAME case_dambreak3d_checks
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_case_run.py
      ${CMAKE_CURRENT_BINARY_DIR}/dambreak3d dambreak3d --fluids water --end 0.5)
  set_tests_properties(case_dambreak3d_checks PROPERTIES LABELS "case" FIXTURES_REQUIRED dambreak3d_output)
endif()

find_program(PVPYTHON pvpython)
if(PVPYTHON)
  foreach(c dambreak2fluid_coarse:dambreak2fluid dambreak3d:dambreak3d)
    string(REPLACE ":" ";" parts ${c})
    list(GET parts 0 dir)
    list(GET parts 1 base)
    add_test(NAME case_${dir}_paraview
      COMMAND ${PVPYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_case_paraview.py
        ${CMAKE_CURRENT_BINARY_DIR}/${dir} ${base})
    set_tests_properties(case_${dir}_paraview PROPERTIES LABELS "case;io;nosan"
      FIXTURES_REQUIRED ${base}_output TIMEOUT ${MLSPH_TIMEOUT_300})
  endforeach()
  # scripts/paraview-headline renders the coarse headline output at t = 1.5 s from both formats:
  # the PNGs exist, have the asked size and are not blank; bad input exits 2.
  find_program(XVFB Xvfb)
  set(png_reader 1)
  if(EXISTS /usr/bin/python3)
    execute_process(COMMAND /usr/bin/python3 -c "import matplotlib.image, numpy"
      RESULT_VARIABLE png_reader OUTPUT_QUIET ERROR_QUIET)
  endif()
  if(png_reader EQUAL 0 AND (XVFB OR DEFINED ENV{DISPLAY}))
    add_test(NAME case_dambreak2fluid_coarse_paraview_headline
      COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_paraview_headline.py
        ${PROJECT_SOURCE_DIR}/scripts/paraview-headline ${CMAKE_CURRENT_BINARY_DIR}/dambreak2fluid_coarse
        ${CMAKE_CURRENT_BINARY_DIR}/paraview_headline --time 1.5 --size 600x450)
    set_tests_properties(case_dambreak2fluid_coarse_paraview_headline PROPERTIES
      LABELS "case;io;nosan" FIXTURES_REQUIRED dambreak2fluid_output TIMEOUT ${MLSPH_TIMEOUT_300})
  endif()
endif()

# Checkpoints, restarts and stopping (docs/restart.md): a restarted run gives the same bits as an
# uninterrupted one; SIGINT / SIGTERM / SIGKILL leave complete files; a run that stops itself
# keeps its last good state; bad checkpoints are refused with exit 2.
if(EXISTS /usr/bin/python3)
  foreach(mode bitwise kill failure bad)
    add_test(NAME restart_${mode}
      COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_restart.py ${mode} --run ${RUN}
        --case ${PROJECT_SOURCE_DIR}/cases/dambreak2fluid.toml --out ${CMAKE_CURRENT_BINARY_DIR}/restart_${mode})
    set_tests_properties(restart_${mode} PROPERTIES LABELS "restart;cli" TIMEOUT ${MLSPH_TIMEOUT_300})
  endforeach()
  # The same bits with the pairwise viscous operator and particle shifting (their per-evaluation
  # arrays are not solver state): the Taylor-Green case at 20 x 20.
  add_test(NAME restart_bitwise_viscous_shifting
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_restart.py bitwise --run ${RUN}
      --case ${PROJECT_SOURCE_DIR}/cases/taylorgreen.toml --out ${CMAKE_CURRENT_BINARY_DIR}/restart_viscous
      --coarse particles.spacing=0.05 output.interval=0.05 "output.formats=['vtk','hdf5']" --end 0.7)
  set_tests_properties(restart_bitwise_viscous_shifting PROPERTIES LABELS "restart;cli" TIMEOUT ${MLSPH_TIMEOUT_300})
  # The one-evaluation integrator carries the last midpoint's rates into the next step: they are
  # state, and the checkpoint keeps them (docs/formulation.md, Sec. 7).
  add_test(NAME restart_bitwise_pec
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_restart.py bitwise --run ${RUN}
      --case ${PROJECT_SOURCE_DIR}/cases/dambreak2fluid.toml --out ${CMAKE_CURRENT_BINARY_DIR}/restart_pec
      --coarse particles.spacing=0.08 output.interval=0.05 "time.integrator='pec'")
  set_tests_properties(restart_bitwise_pec PROPERTIES LABELS "restart;cli" TIMEOUT ${MLSPH_TIMEOUT_300})
endif()

# The key tables of docs/case-files.md are those the key declarations give (mlsph-run
# --list-keys), and the check finds a table that is not (a copy with one range changed).
if(EXISTS /usr/bin/python3)
  add_test(NAME case_keys_doc
    COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/case-keys-doc ${RUN}
      ${PROJECT_SOURCE_DIR}/docs/case-files.md)
  add_test(NAME case_keys_doc_finds_a_stale_table
    COMMAND ${CMAKE_COMMAND} -DRUN=${RUN} -DSCRIPT=${PROJECT_SOURCE_DIR}/scripts/case-keys-doc
      -DDOC=${PROJECT_SOURCE_DIR}/docs/case-files.md -DWORK=${CMAKE_CURRENT_BINARY_DIR}/case_keys_doc
      -P ${CMAKE_CURRENT_SOURCE_DIR}/run_case_keys_doc_stale.cmake)
  set_tests_properties(case_keys_doc case_keys_doc_finds_a_stale_table PROPERTIES LABELS "cli"
    TIMEOUT ${MLSPH_TIMEOUT_120})
endif()
