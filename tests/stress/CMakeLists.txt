# The fast subset of the stress matrix (scripts/stress-matrix, docs/robustness.md): hard cases at
# coarse resolution, each run and then checked by check_stress_run.py (finished, no particle lost,
# no wall penetration, volume within 1 %, and where the energy column says so the total energy
# never more than 1 % of the potential-energy scale above its start). About a minute together;
# label "stress", which the release and asan test presets include.
set(RUN $<TARGET_FILE:mlsph-run>)
set(S ${PROJECT_SOURCE_DIR}/tests/data/stress)
set(common --threads 1 -q --progress none --set output.interval=0 --set time.min_dt=1e-5)

# name | case | end time | fluids (,-separated) | energy rise: check or print | extra arguments
# ratio10 only prints its energy: at dx = 0.16 m the two-fluid impact gains energy
# (docs/robustness.md, "In the test suite").
set(stress_rows
  "obstacle|${S}/dambreak_obstacle.toml|2.0|water|check|--set particles.spacing=0.1 --set time.end=2"
  "h2|${S}/dambreak_wall.toml|2.0|water|check|--set particles.spacing=0.1 --set particles.h_over_dx=2 --set time.end=2"
  "jitter|${PROJECT_SOURCE_DIR}/cases/hydrostatic.toml|1.0|water|check|--set particles.spacing=0.1 --set particles.jitter=0.3 --set time.end=1"
  "ratio10|${PROJECT_SOURCE_DIR}/cases/dambreak2fluid.toml|1.5|A,B|print|--set particles.spacing=0.16 --set fluid[1].density=10000 --set time.end=1.5")
find_package(Python3 COMPONENTS Interpreter)
foreach(row ${stress_rows})
  string(REPLACE "|" ";" parts "${row}")
  list(GET parts 0 name)
  list(GET parts 1 case)
  list(GET parts 2 end)
  list(GET parts 3 fluids)
  list(GET parts 4 energy)
  list(GET parts 5 args)
  separate_arguments(extra UNIX_COMMAND "${args}")
  string(REPLACE "," ";" fluids "${fluids}")
  get_filename_component(base ${case} NAME_WE)
  set(dir ${CMAKE_CURRENT_BINARY_DIR}/${name})
  add_test(NAME stress_${name} COMMAND ${RUN} ${case} -o ${dir} ${common} ${extra})
  set_tests_properties(stress_${name} PROPERTIES LABELS "stress" TIMEOUT ${MLSPH_TIMEOUT_300}
    FIXTURES_SETUP stress_${name}_output)
  set(energy_check)
  if(energy STREQUAL "check")
    set(energy_check --max-energy-rise 0.01)
  endif()
  if(EXISTS /usr/bin/python3)
    add_test(NAME stress_${name}_checks
      COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_stress_run.py ${dir} ${base}
        --fluids ${fluids} --end ${end} ${energy_check})
    set_tests_properties(stress_${name}_checks PROPERTIES LABELS "stress"
      FIXTURES_REQUIRED stress_${name}_output)
  endif()
endforeach()
