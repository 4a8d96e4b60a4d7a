# libFuzzer targets (clang only; configure with the "fuzz" preset, run scripts/fuzz-case-reader).
# The reader and scene-builder sources are compiled into the target itself, and toml++ in its
# header-only form, so that the parser is instrumented too: the packaged libtomlplusplus.so is
# built without coverage or sanitizers, and the fuzzer would be blind inside it.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "MLSPH_BUILD_FUZZ needs clang (libFuzzer): configure with --preset fuzz")
endif()
set(MLSPH_FUZZ_SANITIZE "fuzzer,address,undefined" CACHE STRING "-fsanitize= for the fuzz targets")

add_executable(fuzz_case_reader
  fuzz_case_reader.cpp
  ${PROJECT_SOURCE_DIR}/src/case/case_reader.cpp
  ${PROJECT_SOURCE_DIR}/src/case/case_error.cpp
  ${PROJECT_SOURCE_DIR}/src/geometry/scene_builder.cpp
  ${PROJECT_SOURCE_DIR}/src/geometry/scene_checks.cpp
  ${PROJECT_SOURCE_DIR}/src/geometry/scene_fluids.cpp
  ${PROJECT_SOURCE_DIR}/src/geometry/scene_walls.cpp)
target_include_directories(fuzz_case_reader PRIVATE ${PROJECT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(fuzz_case_reader PRIVATE TOML_HEADER_ONLY=1)
target_link_libraries(fuzz_case_reader PRIVATE mlsph::core CGAL::CGAL fmt::fmt)
target_compile_options(fuzz_case_reader PRIVATE
  -fsanitize=${MLSPH_FUZZ_SANITIZE} -fno-sanitize-recover=all -fno-omit-frame-pointer -g)
target_link_options(fuzz_case_reader PRIVATE -fsanitize=${MLSPH_FUZZ_SANITIZE})
