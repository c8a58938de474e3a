# Peers for bench_triangulate: the GLU tessellator (Debian libglu1-mesa-dev;
# gluTess* needs no GL context) and CGAL's CDT, reached through libgeo's shim.
find_library(GEO_GLU_LIB GLU)
find_path(GEO_GLU_INCLUDE GL/glu.h)
if(GEO_GLU_LIB AND GEO_GLU_INCLUDE)
  target_compile_definitions(${GEO_BENCH_TARGET} PRIVATE GEO_BENCH_HAVE_GLU=1)
  target_include_directories(${GEO_BENCH_TARGET} PRIVATE ${GEO_GLU_INCLUDE})
  target_link_libraries(${GEO_BENCH_TARGET} PRIVATE ${GEO_GLU_LIB})
endif()
