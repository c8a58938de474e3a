# libFuzzer targets, one per parser. Configure a separate build with clang:
#   CC=clang CXX=clang++ cmake -S . -B build-fuzz -DGEO_FUZZ=ON -DGEO_BUILD_TESTS=OFF
#   cmake --build build-fuzz --target fuzz_obj && build-fuzz/tests/fuzz/fuzz_obj -max_total_time=600 CORPUS_DIR
# tests/fuzz/run builds them all and runs each for a fixed time on seed corpora.
# The library itself must carry libFuzzer's coverage instrumentation, or the
# fuzzer sees only the harness and mutates blindly.
target_compile_options(geo_objects PRIVATE -fsanitize=fuzzer-no-link)
file(GLOB GEO_FUZZ_TARGETS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.c)
foreach(src ${GEO_FUZZ_TARGETS})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/libgeo/src)
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(${name} PRIVATE geo)
endforeach()
