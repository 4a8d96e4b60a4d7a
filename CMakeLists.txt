cmake_minimum_required(VERSION 3.25)
# C is enabled because FindHDF5's try_compile needs it.
project(mlsph VERSION 0.1.0 DESCRIPTION "Moving Least Squares Particle Hydrodynamics" LANGUAGES C CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(BUILD_SHARED_LIBS "Build mlsph as a shared library" ON)
option(MLSPH_BUILD_TESTS "Build the tests" ON)
option(MLSPH_BUILD_BENCH "Build the benchmarks (needs Google Benchmark)" ON)
option(MLSPH_BUILD_APPS "Build mlsph-run" ON)
option(MLSPH_NATIVE "Tune for the building machine (-march=native)" OFF)
option(MLSPH_PAIR_DOUBLE "Store (dW/dr)/r of every pair in double instead of a 16-bit fixed point, and W (particle shifting) in double instead of float" OFF)
option(MLSPH_PAIR_FLOAT "Store N and grad N of every pair in float instead of double (less memory; sum N = 1 and the internal force balance then hold only to about 1e-8)" OFF)
option(MLSPH_BUILD_FUZZ "Build the libFuzzer targets (clang; see scripts/fuzz-case-reader)" OFF)
set(MLSPH_SANITIZE "" CACHE STRING "Sanitizers to enable, e.g. address,undefined")

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(CGAL REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(fmt REQUIRED)
find_package(muparser REQUIRED) # analytic initial fields in case files

if(MLSPH_SANITIZE)
  add_compile_options(-fsanitize=${MLSPH_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${MLSPH_SANITIZE})
endif()

# ---- mlsph::core: the header-only numerical core (Eigen, OpenMP) ----
add_library(mlsph_core INTERFACE)
add_library(mlsph::core ALIAS mlsph_core)
set_target_properties(mlsph_core PROPERTIES EXPORT_NAME core)
target_include_directories(mlsph_core INTERFACE
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(mlsph_core INTERFACE Eigen3::Eigen OpenMP::OpenMP_CXX)
target_compile_features(mlsph_core INTERFACE cxx_std_20)
if(MLSPH_NATIVE)
  target_compile_options(mlsph_core INTERFACE -march=native)
endif()
if(MLSPH_PAIR_DOUBLE)
  target_compile_definitions(mlsph_core INTERFACE MLSPH_PAIR_DOUBLE)
endif()
if(MLSPH_PAIR_FLOAT)
  target_compile_definitions(mlsph_core INTERFACE MLSPH_PAIR_FLOAT)
endif()

configure_file(cmake/version.hpp.in ${PROJECT_BINARY_DIR}/include/mlsph/version.hpp @ONLY)

# ---- mlsph::mlsph: the library (case files, geometry, output) ----
add_subdirectory(src)

if(MLSPH_BUILD_APPS)
  add_subdirectory(apps)
endif()

if(MLSPH_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

if(MLSPH_BUILD_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

if(MLSPH_BUILD_BENCH)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_subdirectory(bench)
  else()
    message(STATUS "Google Benchmark not found: bench/ is not built")
  endif()
endif()

# ---- install and package export ----
install(DIRECTORY include/mlsph DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES ${PROJECT_BINARY_DIR}/include/mlsph/version.hpp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/mlsph)
install(TARGETS mlsph_core mlsph EXPORT mlsphTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT mlsphTargets NAMESPACE mlsph:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/mlsph)
configure_package_config_file(cmake/mlsphConfig.cmake.in
  ${PROJECT_BINARY_DIR}/mlsphConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/mlsph)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/mlsphConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/mlsphConfig.cmake ${PROJECT_BINARY_DIR}/mlsphConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/mlsph)
