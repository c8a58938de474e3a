# Tiny applications built against an installed libgeo through its CMake
# package, as an embedding application would: the README's example and a
# program that calls every optional backend's header (backends.c).
cmake_minimum_required(VERSION 3.20)
project(geo_consumer C)
find_package(libgeo REQUIRED)
add_executable(consumer example.c)
target_link_libraries(consumer PRIVATE libgeo::geo)
add_executable(backends backends.c)
set_target_properties(backends PROPERTIES C_STANDARD 11 C_STANDARD_REQUIRED ON)
target_link_libraries(backends PRIVATE libgeo::geo)
