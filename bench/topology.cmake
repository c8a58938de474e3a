# Peer for bench_topology: OpenMesh (Debian libopenmesh-dev).
find_library(GEO_OPENMESH_CORE_LIB OpenMeshCore)
if(GEO_OPENMESH_CORE_LIB)
  target_link_libraries(${GEO_BENCH_TARGET} PRIVATE ${GEO_OPENMESH_CORE_LIB})
  target_compile_definitions(${GEO_BENCH_TARGET} PRIVATE _USE_MATH_DEFINES)
  # OpenMesh headers trip GCC 12 false positives under -Werror.
  target_compile_options(${GEO_BENCH_TARGET} PRIVATE -Wno-maybe-uninitialized)
endif()
