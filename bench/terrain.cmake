# Peer for bench_terrain: stb_perlin, the header-only noise of Debian's
# libstb-dev (the bench defines STB_PERLIN_IMPLEMENTATION itself).
find_path(GEO_STB_INCLUDE_DIR stb/stb_perlin.h)
if(GEO_STB_INCLUDE_DIR)
  target_include_directories(${GEO_BENCH_TARGET} PRIVATE ${GEO_STB_INCLUDE_DIR})
else()
  message(WARNING "bench_terrain needs stb/stb_perlin.h (Debian libstb-dev)")
endif()
