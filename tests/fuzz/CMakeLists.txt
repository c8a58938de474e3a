# libFuzzer targets, one per parser. Configure a separate build with clang:
#   CC=clang CXX=clang++ cmake -S . -B build-fuzz -DGEO_FUZZ=ON -DGEO_BUILD_TESTS=OFF
#   cmake --build build-fuzz --target fuzz_obj && build-fuzz/tests/fuzz/fuzz_obj -max_total_time=600 CORPUS_DIR
# tests/fuzz/run builds them all and runs each for a fixed time on seed corpora.
# The library carries libFuzzer's coverage instrumentation in such a build
# (libgeo/CMakeLists.txt, GEO_FUZZ), or the fuzzer would see only the harness.
# One target per parser, each listed here.
foreach(name
    fuzz_bpt
    fuzz_drc
    fuzz_mtl
    fuzz_obj
    fuzz_off
    fuzz_ply
    fuzz_pts
    fuzz_stl)
  add_executable(${name} ${name}.c)
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(${name} PRIVATE geo)
endforeach()
