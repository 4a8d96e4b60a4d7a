# The library: everything that needs a heavy dependency (toml++, HDF5, CGAL, fmt) or is not a
# template. Sources are picked up by directory so that a new file needs no edit here.
file(GLOB_RECURSE MLSPH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(mlsph ${MLSPH_SOURCES})
add_library(mlsph::mlsph ALIAS mlsph)
set_target_properties(mlsph PROPERTIES EXPORT_NAME mlsph VERSION ${PROJECT_VERSION}
  SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR} POSITION_INDEPENDENT_CODE ON)
target_include_directories(mlsph PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(mlsph PUBLIC mlsph::core
  PRIVATE hdf5::hdf5 CGAL::CGAL tomlplusplus::tomlplusplus fmt::fmt muparser::muparser)
target_compile_options(mlsph PRIVATE -Wall -Wextra)
