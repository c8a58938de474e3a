# Peer for bench_mesh: meshoptimizer (Debian libmeshoptimizer-dev).
find_library(GEO_MESHOPTIMIZER_LIB meshoptimizer)
if(GEO_MESHOPTIMIZER_LIB)
  target_link_libraries(${GEO_BENCH_TARGET} PRIVATE ${GEO_MESHOPTIMIZER_LIB} m)
endif()
