# Peer for bench_tessellate: GLU's NURBS tessellator (libglu1-mesa-dev), used in
# GLU_NURBS_TESSELLATOR callback mode, which needs no GL context.
find_path(GEO_GLU_INCLUDE GL/glu.h)
find_library(GEO_GLU_LIBRARY GLU)
find_library(GEO_GL_LIBRARY GL)
if(GEO_GLU_INCLUDE AND GEO_GLU_LIBRARY)
  target_include_directories(${GEO_BENCH_TARGET} PRIVATE ${GEO_GLU_INCLUDE})
  target_link_libraries(${GEO_BENCH_TARGET} PRIVATE ${GEO_GLU_LIBRARY} ${GEO_GL_LIBRARY})
else()
  message(WARNING "bench_tessellate needs GLU (libglu1-mesa-dev)")
endif()
