# Side-by-side benchmarks against peer libraries (not part of `all`; built by
# bench/run). Every bench/bench_NAME.c or .cpp becomes the executable
# bench_NAME linked to libgeo; bench/NAME.cmake, when present, adds its peers.
file(GLOB GEO_BENCHES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.c ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
add_library(geo_benchutil STATIC benchutil.c)
target_include_directories(geo_benchutil PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(geo_benchutil PUBLIC geo)
foreach(src ${GEO_BENCHES})
  get_filename_component(name ${src} NAME_WE)
  string(REGEX REPLACE "^bench_" "" short ${name})
  add_executable(${name} ${src})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/libgeo/src)
  target_link_libraries(${name} PRIVATE geo_benchutil)
  set(GEO_BENCH_TARGET ${name})
  include(${CMAKE_CURRENT_SOURCE_DIR}/${short}.cmake OPTIONAL)
endforeach()
