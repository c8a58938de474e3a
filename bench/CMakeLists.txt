# Side-by-side benchmarks against peer libraries (not part of `all`; built by
# bench/run). Every benchmark is listed here: geo_bench(NAME SOURCE) makes the
# executable bench_NAME linked to libgeo, and the block after it adds its peers.
add_library(geo_benchutil STATIC benchutil.c)
target_include_directories(geo_benchutil PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(geo_benchutil PUBLIC geo)
function(geo_bench name src)
  add_executable(bench_${name} ${src})
  target_link_libraries(bench_${name} PRIVATE geo_benchutil)
endfunction()

geo_bench(batch bench_batch.c)
# bench_batch runs `geo batch` against GNU parallel (Debian parallel) and, when
# mpirun is there (Debian openmpi-bin), on MPI ranks: programs, found at run time.
target_compile_definitions(bench_batch PRIVATE "GEO_CLI_PATH=\"$<TARGET_FILE:geo_cli>\""
                                               "GEO_BENCH_DATA_DIR=\"${PROJECT_SOURCE_DIR}/data\"")
add_dependencies(bench_batch geo_cli)

geo_bench(formats bench_formats.c)
# bench_formats compares with assimp (Debian libassimp-dev).
pkg_check_modules(ASSIMP REQUIRED IMPORTED_TARGET assimp)
target_link_libraries(bench_formats PRIVATE PkgConfig::ASSIMP)

geo_bench(io bench_io.cpp)
# Peers of bench_io: tinyobjloader and assimp (Debian libtinyobjloader-dev,
# libassimp-dev). The bench also runs the `geo` binary end to end.
find_package(tinyobjloader CONFIG REQUIRED)
pkg_check_modules(ASSIMP REQUIRED IMPORTED_TARGET assimp)
target_link_libraries(bench_io PRIVATE tinyobjloader::tinyobjloader PkgConfig::ASSIMP)
target_compile_definitions(bench_io PRIVATE "GEO_CLI_PATH=\"$<TARGET_FILE:geo_cli>\"")
add_dependencies(bench_io geo_cli)

geo_bench(lod bench_lod.cpp)
# Peers of bench_lod: meshoptimizer, CGAL (header-only, gmp/mpfr, Eigen for
# the Garland-Heckbert policies), OpenMesh, and for the textured table gltfpack. Found by library and header
# so that configuring never depends on them; the bench needs all three.
find_library(GEO_LOD_MESHOPT_LIB meshoptimizer)
find_library(GEO_LOD_OPENMESH_CORE OpenMeshCore)
find_library(GEO_LOD_OPENMESH_TOOLS OpenMeshTools)
find_library(GEO_LOD_GMP gmp)
find_library(GEO_LOD_MPFR mpfr)
find_path(GEO_LOD_EIGEN Eigen/Dense PATH_SUFFIXES eigen3)
find_path(GEO_LOD_CGAL CGAL/version.h)
if(GEO_LOD_MESHOPT_LIB AND GEO_LOD_OPENMESH_CORE AND GEO_LOD_OPENMESH_TOOLS AND GEO_LOD_GMP AND GEO_LOD_MPFR
   AND GEO_LOD_EIGEN AND GEO_LOD_CGAL)
  target_include_directories(bench_lod SYSTEM PRIVATE ${GEO_LOD_EIGEN} ${GEO_LOD_CGAL})
  target_link_libraries(bench_lod PRIVATE ${GEO_LOD_MESHOPT_LIB} ${GEO_LOD_OPENMESH_TOOLS}
                        ${GEO_LOD_OPENMESH_CORE} ${GEO_LOD_MPFR} ${GEO_LOD_GMP})
  # The textured table reads glTF inputs and gltfpack's output through assimp
  # (Debian libassimp-dev); gltfpack (Debian gltfpack) runs as a program.
  pkg_check_modules(ASSIMP REQUIRED IMPORTED_TARGET assimp)
  target_link_libraries(bench_lod PRIVATE PkgConfig::ASSIMP)
  # ...and times the `geo` binary end to end beside it.
  target_compile_definitions(bench_lod PRIVATE "GEO_CLI_PATH=\"$<TARGET_FILE:geo_cli>\"")
  add_dependencies(bench_lod geo_cli)
  target_compile_definitions(bench_lod PRIVATE _USE_MATH_DEFINES CGAL_EIGEN3_ENABLED)
  # CGAL's interval arithmetic needs the rounding mode honoured; OpenMesh's
  # property vectors trip GCC 12's maybe-uninitialized inside libstdc++.
  target_compile_options(bench_lod PRIVATE -frounding-math -Wno-maybe-uninitialized)
else()
  message(STATUS "bench_lod: meshoptimizer, OpenMesh, CGAL or Eigen missing; it will not build")
endif()

geo_bench(mesh bench_mesh.c)
# Peer for bench_mesh: meshoptimizer (Debian libmeshoptimizer-dev).
find_library(GEO_MESHOPTIMIZER_LIB meshoptimizer)
if(GEO_MESHOPTIMIZER_LIB)
  target_link_libraries(bench_mesh PRIVATE ${GEO_MESHOPTIMIZER_LIB} m)
endif()

geo_bench(render bench_render.c)
# bench_render: the GL renderer (when built) and meshoptimizer as the vertex
# cache order peer (Debian libmeshoptimizer-dev).
if(TARGET geo_render)
  target_link_libraries(bench_render PRIVATE geo_render)
  target_compile_definitions(bench_render PRIVATE GEO_BENCH_HAVE_RENDER=1)
endif()
find_library(GEO_RENDER_MESHOPT_LIB meshoptimizer)
if(GEO_RENDER_MESHOPT_LIB)
  target_link_libraries(bench_render PRIVATE ${GEO_RENDER_MESHOPT_LIB} m)
  target_compile_definitions(bench_render PRIVATE GEO_BENCH_HAVE_MESHOPT=1)
endif()

geo_bench(terrain bench_terrain.c)
# Peer for bench_terrain: stb_perlin, the header-only noise of Debian's
# libstb-dev (the bench defines STB_PERLIN_IMPLEMENTATION itself).
find_path(GEO_STB_INCLUDE_DIR stb/stb_perlin.h)
if(GEO_STB_INCLUDE_DIR)
  target_include_directories(bench_terrain PRIVATE ${GEO_STB_INCLUDE_DIR})
else()
  message(WARNING "bench_terrain needs stb/stb_perlin.h (Debian libstb-dev)")
endif()

geo_bench(tessellate bench_tessellate.c)
# Peer for bench_tessellate: GLU's NURBS tessellator (libglu1-mesa-dev), used in
# GLU_NURBS_TESSELLATOR callback mode, which needs no GL context.
find_path(GEO_GLU_INCLUDE GL/glu.h)
find_library(GEO_GLU_LIBRARY GLU)
find_library(GEO_GL_LIBRARY GL)
if(GEO_GLU_INCLUDE AND GEO_GLU_LIBRARY)
  target_include_directories(bench_tessellate PRIVATE ${GEO_GLU_INCLUDE})
  target_link_libraries(bench_tessellate PRIVATE ${GEO_GLU_LIBRARY} ${GEO_GL_LIBRARY})
else()
  message(WARNING "bench_tessellate needs GLU (libglu1-mesa-dev)")
endif()

geo_bench(topology bench_topology.cpp)
# Peer for bench_topology: OpenMesh (Debian libopenmesh-dev).
find_library(GEO_OPENMESH_CORE_LIB OpenMeshCore)
if(GEO_OPENMESH_CORE_LIB)
  target_link_libraries(bench_topology PRIVATE ${GEO_OPENMESH_CORE_LIB})
  target_compile_definitions(bench_topology PRIVATE _USE_MATH_DEFINES)
  # OpenMesh headers trip GCC 12 false positives under -Werror.
  target_compile_options(bench_topology PRIVATE -Wno-maybe-uninitialized)
endif()

geo_bench(triangulate bench_triangulate.c)
# Peers for bench_triangulate: the GLU tessellator (Debian libglu1-mesa-dev;
# gluTess* needs no GL context) and CGAL's CDT, reached through libgeo's shim.
find_library(GEO_GLU_LIB GLU)
find_path(GEO_GLU_INCLUDE GL/glu.h)
if(GEO_GLU_LIB AND GEO_GLU_INCLUDE)
  target_compile_definitions(bench_triangulate PRIVATE GEO_BENCH_HAVE_GLU=1)
  target_include_directories(bench_triangulate PRIVATE ${GEO_GLU_INCLUDE})
  target_link_libraries(bench_triangulate PRIVATE ${GEO_GLU_LIB})
endif()
