# A project outside the mlsph tree that uses the installed package.
cmake_minimum_required(VERSION 3.25)
project(mlsph_consumer LANGUAGES C CXX)
find_package(mlsph REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE mlsph::mlsph)
