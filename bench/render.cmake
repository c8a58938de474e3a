# bench_render: the GL renderer (when built) and meshoptimizer as the vertex
# cache order peer (Debian libmeshoptimizer-dev).
if(TARGET geo_render)
  target_link_libraries(${GEO_BENCH_TARGET} PRIVATE geo_render)
  target_compile_definitions(${GEO_BENCH_TARGET} PRIVATE GEO_BENCH_HAVE_RENDER=1)
endif()
find_library(GEO_RENDER_MESHOPT_LIB meshoptimizer)
if(GEO_RENDER_MESHOPT_LIB)
  target_link_libraries(${GEO_BENCH_TARGET} PRIVATE ${GEO_RENDER_MESHOPT_LIB} m)
  target_compile_definitions(${GEO_BENCH_TARGET} PRIVATE GEO_BENCH_HAVE_MESHOPT=1)
endif()
