# Determinism across optimisation levels: test_terrain links a second copy of
# the generator sources compiled at -O0 (public names prefixed o0_ through
# internal/o0_rename.h) and compares its output bit for bit with the library,
# which is built at the configuration's level (-O3 in Release).
if(TARGET test_terrain)
  add_library(geo_terrain_o0 OBJECT ${PROJECT_SOURCE_DIR}/libgeo/src/noise.c ${PROJECT_SOURCE_DIR}/libgeo/src/terrain.c)
  target_compile_options(geo_terrain_o0 PRIVATE -O0)
  target_compile_definitions(geo_terrain_o0 PRIVATE GEO_O0_COPY=1 ${GEO_PRIVATE_DEFINES})
  target_include_directories(geo_terrain_o0 PRIVATE ${PROJECT_SOURCE_DIR}/libgeo/include
                             ${PROJECT_SOURCE_DIR}/libgeo/src)
  target_sources(test_terrain PRIVATE $<TARGET_OBJECTS:geo_terrain_o0>)
endif()
