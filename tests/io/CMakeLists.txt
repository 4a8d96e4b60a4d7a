# Output-layer tests that read what the writers produce with the real readers: the HDF5 C API
# (test_io_hdf5) and ParaView's pvpython (io_paraview_check, only if pvpython is found).
add_executable(test_io_hdf5 test_io_hdf5.cpp)
target_link_libraries(test_io_hdf5 PRIVATE mlsph::mlsph hdf5::hdf5 GTest::gtest_main)
target_compile_definitions(test_io_hdf5 PRIVATE MLSPH_BINARY_DIR="${PROJECT_BINARY_DIR}")
target_include_directories(test_io_hdf5 PRIVATE ${PROJECT_SOURCE_DIR}/tests) # support/
gtest_discover_tests(test_io_hdf5 DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit)

add_executable(write_sample_output write_sample_output.cpp)
target_link_libraries(write_sample_output PRIVATE mlsph::mlsph)

find_program(PVPYTHON pvpython)
if(PVPYTHON)
  set(sample_dir ${CMAKE_CURRENT_BINARY_DIR}/paraview-sample)
  add_test(NAME io_sample_output_clean COMMAND ${CMAKE_COMMAND} -E rm -rf ${sample_dir})
  add_test(NAME io_sample_output COMMAND write_sample_output ${sample_dir})
  add_test(NAME io_paraview_check
    COMMAND ${PVPYTHON} --force-offscreen-rendering ${CMAKE_CURRENT_SOURCE_DIR}/check_paraview.py
      ${sample_dir} sample2d:400:2 sample3d:343:3)
  set_tests_properties(io_sample_output_clean PROPERTIES FIXTURES_SETUP io_sample_clean
    LABELS "io;nosan")
  set_tests_properties(io_sample_output PROPERTIES FIXTURES_SETUP io_sample
    FIXTURES_REQUIRED io_sample_clean LABELS "io;nosan")
  set_tests_properties(io_paraview_check PROPERTIES FIXTURES_REQUIRED io_sample
    LABELS "io;nosan" TIMEOUT ${MLSPH_TIMEOUT_300})
else()
  message(STATUS "pvpython not found: the ParaView output check is not registered")
endif()

# The Python reader python/mlsph (docs/output.md), installed with pip into the build tree, on a
# tiny run of its own: frames, series, summary and case text against h5py / the files directly.
if(EXISTS /usr/bin/python3)
  add_test(NAME io_python_reader
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_python_reader.py
      --binary $<TARGET_FILE:mlsph-run> --case ${PROJECT_SOURCE_DIR}/cases/dambreak2fluid.toml
      --package ${PROJECT_SOURCE_DIR}/python --work ${CMAKE_CURRENT_BINARY_DIR}/python-reader)
  set_tests_properties(io_python_reader PROPERTIES LABELS "io;case" SKIP_RETURN_CODE 77
    TIMEOUT ${MLSPH_TIMEOUT_300})
endif()
