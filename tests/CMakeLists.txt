find_package(GTest REQUIRED)
include(GoogleTest)

# One GoogleTest executable per file tests/unit/test_*.cpp; each TEST becomes a ctest.
file(GLOB MLSPH_UNIT_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/test_*.cpp)
foreach(src ${MLSPH_UNIT_TESTS})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE mlsph::mlsph GTest::gtest_main GTest::gmock)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    MLSPH_SOURCE_DIR="${PROJECT_SOURCE_DIR}" MLSPH_BINARY_DIR="${PROJECT_BINARY_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit)
endforeach()

# Per-test timeouts of the whole-program tests, MLSPH_TIMEOUT_<seconds>: the sanitizer preset
# sets the scale to 5 (its runs are 2 to 5 times slower, and a loaded machine doubles that).
set(MLSPH_TEST_TIMEOUT_SCALE 1 CACHE STRING "Factor on the timeouts of the whole-program tests")
foreach(t 120 300 600)
  math(EXPR MLSPH_TIMEOUT_${t} "${t} * ${MLSPH_TEST_TIMEOUT_SCALE}")
endforeach()

# Output readers (HDF5 C API, ParaView's pvpython) check what the writers produce.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/io/CMakeLists.txt)
  add_subdirectory(io)
endif()

# Tests that run whole programs (cases, the CLI, readers) are in tests/cases.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/cases/CMakeLists.txt)
  add_subdirectory(cases)
endif()

# The fast subset of the stress matrix (label "stress"), see docs/robustness.md.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/stress/CMakeLists.txt)
  add_subdirectory(stress)
endif()

# The validation cases (scripts/validate): fast variants in the default suite, full ones
# under the label "validation".
if(EXISTS /usr/bin/python3 AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/validation/CMakeLists.txt)
  add_subdirectory(validation)
endif()

# Checks of the tracked files: no_machine_paths (no machine's absolute path: the reference data
# is found by option) and docs_reference (the docs are a reference, not a diary: no docs/*.md or
# README.md names a work session; a section gives the measurement, the command and the commit).
if(EXISTS /usr/bin/python3 AND EXISTS ${PROJECT_SOURCE_DIR}/.git)
  foreach(check no_machine_paths:check_no_machine_paths docs_reference:check_docs_reference)
    string(REPLACE ":" ";" parts ${check})
    list(GET parts 0 name)
    list(GET parts 1 script)
    add_test(NAME ${name}
      COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/support/${script}.py ${PROJECT_SOURCE_DIR})
    set_tests_properties(${name} PROPERTIES LABELS "case")
  endforeach()
endif()

# The installed package works for a consumer: install into the build tree, then configure and
# build tests/consumer against it with find_package(mlsph).
add_test(NAME install_consumer
  COMMAND ${CMAKE_COMMAND}
    -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DBINARY_DIR=${PROJECT_BINARY_DIR}
    -DPREFIX=${PROJECT_BINARY_DIR}/consumer-test/prefix
    -DWORK=${PROJECT_BINARY_DIR}/consumer-test
    -DGENERATOR=${CMAKE_GENERATOR}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer_test.cmake)
set_tests_properties(install_consumer PROPERTIES LABELS "install;nosan" TIMEOUT ${MLSPH_TIMEOUT_600})
