# libFuzzer targets. Configure a separate build with clang:
#   CC=clang CXX=clang++ cmake -S . -B build-fuzz -DGEO_FUZZ=ON -DGEO_BUILD_TESTS=OFF
#   cmake --build build-fuzz --target fuzz_obj && build-fuzz/tests/fuzz/fuzz_obj -max_total_time=600 CORPUS_DIR
# tests/fuzz/run builds them all (with the CGAL, OpenMesh and OpenSubdiv
# back ends, which the algorithm targets exercise) and runs each for a fixed
# time on seed corpora. The library's C sources carry libFuzzer's coverage
# instrumentation in such a build (libgeo/CMakeLists.txt, GEO_FUZZ), or the
# fuzzer would see only the harness; the C++ shims are built with ASan and
# UBSan only (CGAL's templates would swamp the coverage map).
# Parser targets, one per format: the bytes are a file of that format.
set(GEO_FUZZ_PARSERS
    fuzz_bpt
    fuzz_drc
    fuzz_glb
    fuzz_gltf
    fuzz_jpg
    fuzz_mtl
    fuzz_obj
    fuzz_off
    fuzz_ply
    fuzz_png
    fuzz_pts
    fuzz_stl)
# Algorithm targets: the bytes build small meshes and polygons (algo_harness.h,
# at most 64 vertices and 96 faces) that every algorithm runs on with every
# back end, checked by implementation-independent invariants; the first byte
# picks one part of the group per iteration (0: all), so an iteration stays
# cheap. Their findings replay through the same harness (NAME.simplify ... in
# regressions/), and test_property feeds it seeded random meshes. Groups:
#   fuzz_simplify     every LOD mode and peer back end, then geo_mesh_compare
#   fuzz_uv           every uv map, LSCM through CGAL
#   fuzz_csg          BSP build, order and classification; CSG with bsp and cgal
#   fuzz_triangulate  2D polygons and mesh faces through ear, cdt, fan, vector
#   fuzz_surface      normals, PN triangles, subdivision (builtin, OpenSubdiv), patches
set(GEO_FUZZ_ALGORITHMS
    fuzz_csg
    fuzz_simplify
    fuzz_surface
    fuzz_triangulate
    fuzz_uv)
foreach(name ${GEO_FUZZ_PARSERS} ${GEO_FUZZ_ALGORITHMS})
  add_executable(${name} ${name}.c)
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(${name} PRIVATE geo)
endforeach()
