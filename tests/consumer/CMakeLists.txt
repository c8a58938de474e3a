# A tiny application built against an installed libgeo through its CMake
# package, as an embedding application would.
cmake_minimum_required(VERSION 3.20)
project(geo_consumer C)
find_package(libgeo REQUIRED)
add_executable(consumer example.c)
target_link_libraries(consumer PRIVATE libgeo::geo)
