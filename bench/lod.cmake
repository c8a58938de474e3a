# Peers of bench_lod: meshoptimizer, CGAL (header-only, gmp/mpfr, Eigen for
# the Garland-Heckbert policies), OpenMesh.
find_package(meshoptimizer CONFIG REQUIRED)
find_package(CGAL REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenMesh REQUIRED)
target_link_libraries(${GEO_BENCH_TARGET} PRIVATE meshoptimizer::meshoptimizer CGAL::CGAL Eigen3::Eigen
                      OpenMeshCore OpenMeshTools)
target_compile_definitions(${GEO_BENCH_TARGET} PRIVATE _USE_MATH_DEFINES CGAL_EIGEN3_ENABLED)
# OpenMesh's property vectors trip GCC 12's maybe-uninitialized inside libstdc++.
target_compile_options(${GEO_BENCH_TARGET} PRIVATE -Wno-maybe-uninitialized)
