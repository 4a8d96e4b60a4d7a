find_package(CLI11 REQUIRED)
add_executable(mlsph-run mlsph_run.cpp)
target_link_libraries(mlsph-run PRIVATE mlsph::mlsph CLI11::CLI11 fmt::fmt)
# The installed binary finds the installed libmlsph wherever the prefix is moved: a RUNPATH
# relative to itself ($ORIGIN/../lib for the usual layout).
file(RELATIVE_PATH mlsph_bin_to_lib "/${CMAKE_INSTALL_BINDIR}" "/${CMAKE_INSTALL_LIBDIR}")
set_target_properties(mlsph-run PROPERTIES INSTALL_RPATH "$ORIGIN/${mlsph_bin_to_lib}")
install(TARGETS mlsph-run RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
