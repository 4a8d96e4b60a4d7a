find_package(CLI11 REQUIRED)
add_executable(mlsph-run mlsph_run.cpp)
target_link_libraries(mlsph-run PRIVATE mlsph::mlsph CLI11::CLI11 fmt::fmt)
install(TARGETS mlsph-run RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
