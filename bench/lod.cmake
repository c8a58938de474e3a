# Peers of bench_lod: meshoptimizer, CGAL (header-only, gmp/mpfr, Eigen for
# the Garland-Heckbert policies) and OpenMesh. Found by library and header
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
  target_include_directories(${GEO_BENCH_TARGET} SYSTEM PRIVATE ${GEO_LOD_EIGEN} ${GEO_LOD_CGAL})
  target_link_libraries(${GEO_BENCH_TARGET} PRIVATE ${GEO_LOD_MESHOPT_LIB} ${GEO_LOD_OPENMESH_TOOLS}
                        ${GEO_LOD_OPENMESH_CORE} ${GEO_LOD_MPFR} ${GEO_LOD_GMP})
  target_compile_definitions(${GEO_BENCH_TARGET} PRIVATE _USE_MATH_DEFINES CGAL_EIGEN3_ENABLED)
  # CGAL's interval arithmetic needs the rounding mode honoured; OpenMesh's
  # property vectors trip GCC 12's maybe-uninitialized inside libstdc++.
  target_compile_options(${GEO_BENCH_TARGET} PRIVATE -frounding-math -Wno-maybe-uninitialized)
else()
  message(STATUS "bench_lod: meshoptimizer, OpenMesh, CGAL or Eigen missing; it will not build")
endif()
