# The C library: every source is listed here, one per line and sorted, so a
# missing file stops the configure instead of dropping a module. The C++
# shim files under shim/ are added by backends.cmake, each with the C file
# that stands in for it when its backend is off.
set(GEO_C_SOURCES
  src/bsp.c
  src/clock.c
  src/compare.c
  src/csg_repair.c
  src/curve.c
  src/draco.c
  src/enum_names.c
  src/error.c
  src/float_text.c
  src/format_io.c
  src/fractal.c
  src/image.c
  src/image_jpeg.c
  src/image_png.c
  src/internal/hash_table.c
  src/io.c
  src/lod/lod.c
  src/lod/lod_peer.c
  src/lod/loop.c
  src/lod/options.c
  src/lod/pm_file.c
  src/lod/progressive.c
  src/lod/quadric.c
  src/lod/repair.c
  src/lod/setup.c
  src/lod/source_grid.c
  src/memory_limit.c
  src/mesh_build.c
  src/mesh_normals.c
  src/mesh_order.c
  src/mesh_query.c
  src/mesh_storage.c
  src/mesh_topology.c
  src/mesh_transform.c
  src/mesh_validate.c
  src/mesh_weld.c
  src/mtl.c
  src/noise.c
  src/obj_read.c
  src/obj_text.c
  src/obj_write.c
  src/off.c
  src/output.c
  src/patch.c
  src/patch_edges.c
  src/patch_eval.c
  src/patch_grid.c
  src/patch_io.c
  src/patch_tessellate.c
  src/ply.c
  src/pn.c
  src/polygon_crossings.c
  src/polygon_earcut.c
  src/polygon_json.c
  src/polygon_mesh.c
  src/polygon_plane.c
  src/polygon_triangulate.c
  src/polygon_validate.c
  src/polygon_vector.c
  src/raster.c
  src/scene.c
  src/scene_flatten.c
  src/shapes.c
  src/stl.c
  src/subdivide.c
  src/terrain.c
  src/texture_files.c
  src/thread_pool.c
  src/uv.c)
# The glTF reader, built when jansson is found (backends.cmake); listed
# here like every source, so a missing file still stops the configure.
set(GEO_GLTF_SOURCES
  ${CMAKE_CURRENT_SOURCE_DIR}/src/gltf_accessor.c
  ${CMAKE_CURRENT_SOURCE_DIR}/src/gltf_buffers.c
  ${CMAKE_CURRENT_SOURCE_DIR}/src/gltf_draco.c
  ${CMAKE_CURRENT_SOURCE_DIR}/src/gltf_encode_meshopt.c
  ${CMAKE_CURRENT_SOURCE_DIR}/src/gltf_json.c
  ${CMAKE_CURRENT_SOURCE_DIR}/src/gltf_material.c
  ${CMAKE_CURRENT_SOURCE_DIR}/src/gltf_mesh.c
  ${CMAKE_CURRENT_SOURCE_DIR}/src/gltf_meshopt.c
  ${CMAKE_CURRENT_SOURCE_DIR}/src/gltf_read.c
  ${CMAKE_CURRENT_SOURCE_DIR}/src/gltf_write.c
  ${CMAKE_CURRENT_SOURCE_DIR}/src/gltf_write_mesh.c
  ${CMAKE_CURRENT_SOURCE_DIR}/src/scene_extras.c
  ${CMAKE_CURRENT_SOURCE_DIR}/src/scene_write.c)
foreach(f ${GEO_GLTF_SOURCES})
  if(NOT EXISTS ${f})
    message(FATAL_ERROR "libgeo/CMakeLists.txt lists ${f}, which does not exist")
  endif()
endforeach()
set(GEO_PRIVATE_LIBS m)   # plain library names, so the exported targets stay relocatable
# The worker pool (src/thread_pool.c) runs on POSIX threads.
list(APPEND GEO_PRIVATE_LIBS pthread)
set(GEO_PRIVATE_DEFINES)
set(GEO_PRIVATE_INCLUDES)
set(GEO_BACKEND_SOURCES)
set(GEO_SHIM_SOURCES)

# Every optional backend is handled one way: its shim file shim/SHIM when
# FOUND (the option is on and its package is installed), otherwise
# src/MISSING, which defines the same functions returning
# GEO_ERR_UNSUPPORTED with the build option to turn on. Either way every
# public header links, and GEO_HAVE_<NAME> tells the C code which one it got.
# FOUND names a variable.
# GEO_BACKENDS records "NAME=ON|OFF" for the install test.
set(GEO_BACKENDS)
macro(geo_backend NAME FOUND SHIM MISSING)
  if(${FOUND})
    list(APPEND GEO_SHIM_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/shim/${SHIM})
    list(APPEND GEO_PRIVATE_DEFINES GEO_HAVE_${NAME}=1)
    set(GEO_HAVE_${NAME} ON)
    list(APPEND GEO_BACKENDS "${NAME}=ON")
  else()
    list(APPEND GEO_BACKEND_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/src/${MISSING})
    set(GEO_HAVE_${NAME} OFF)
    list(APPEND GEO_BACKENDS "${NAME}=OFF")
  endif()
endmacro()

add_library(geo_objects OBJECT ${GEO_C_SOURCES})

include(backends.cmake)

# JPEG textures (geo/image.h) through libjpeg-turbo (Debian
# libjpeg62-turbo-dev), found when present; without it image_jpeg.c returns
# GEO_ERR_UNSUPPORTED and the JPEG tests skip. PNG decoding uses the libpng
# found above (GEO_HAVE_PNG).
option(GEO_WITH_JPEG "Decode JPEG textures (needs libjpeg-turbo, libjpeg62-turbo-dev)" ON)
set(GEO_HAVE_JPEG OFF)
if(GEO_WITH_JPEG)
  pkg_check_modules(GEO_LIBJPEG QUIET libjpeg)
  if(GEO_LIBJPEG_FOUND)
    list(APPEND GEO_PRIVATE_LIBS jpeg)
    list(APPEND GEO_PRIVATE_INCLUDES ${GEO_LIBJPEG_INCLUDE_DIRS})
    list(APPEND GEO_PRIVATE_DEFINES GEO_HAVE_JPEG=1)
    set(GEO_HAVE_JPEG ON)
  else()
    message(STATUS "libgeo: libjpeg not found (libjpeg62-turbo-dev): JPEG textures disabled")
  endif()
endif()

target_sources(geo_objects PRIVATE ${GEO_BACKEND_SOURCES})
if(GEO_SHIM_SOURCES)
  target_sources(geo_objects PRIVATE ${GEO_SHIM_SOURCES})
  list(APPEND GEO_PRIVATE_LIBS stdc++)
  # GCC 12 reports maybe-uninitialized inside CGAL/Boost/Eigen templates once
  # the sanitizers change inlining; the reports are in those headers, not ours.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    set_property(SOURCE ${GEO_SHIM_SOURCES} APPEND PROPERTY COMPILE_OPTIONS -Wno-maybe-uninitialized)
  endif()
endif()
string(JOIN "\n" GEO_BACKENDS_TEXT ${GEO_BACKENDS})
file(CONFIGURE OUTPUT ${PROJECT_BINARY_DIR}/backends.txt CONTENT "${GEO_BACKENDS_TEXT}\n")

set_target_properties(geo_objects PROPERTIES POSITION_INDEPENDENT_CODE ON C_VISIBILITY_PRESET default)
target_include_directories(geo_objects
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src ${GEO_PRIVATE_INCLUDES})
target_compile_definitions(geo_objects PRIVATE ${GEO_PRIVATE_DEFINES})
# A fuzzing build (tests/fuzz) instruments the library for coverage, or the
# fuzzer would see only the harness and mutate blindly. The C sources only:
# CGAL's and OpenMesh's templates in the shims would add tens of thousands of
# coverage features and a comparison hook at every predicate, which slows the
# algorithm targets many times over and the shim build too; the shims still
# run under ASan + UBSan.
if(GEO_FUZZ)
  set_property(SOURCE ${GEO_C_SOURCES} ${GEO_GLTF_SOURCES} APPEND PROPERTY COMPILE_OPTIONS -fsanitize=fuzzer-no-link)
endif()

# The seeded generators again, compiled at -O0, for the determinism test
# (tests/terrain_bits.c): objects linked ahead of the static library take the
# place of its noise.c and terrain.c, so the same program built twice shows
# whether the two optimisation levels give the same bits.
if(GEO_BUILD_TESTS)
  add_library(geo_terrain_o0 OBJECT src/noise.c src/terrain.c)
  target_compile_options(geo_terrain_o0 PRIVATE -O0)
  target_compile_definitions(geo_terrain_o0 PRIVATE ${GEO_PRIVATE_DEFINES})
  target_include_directories(geo_terrain_o0 PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include
                             ${CMAKE_CURRENT_SOURCE_DIR}/src ${GEO_PRIVATE_INCLUDES})
endif()

add_library(geo STATIC $<TARGET_OBJECTS:geo_objects>)
add_library(geo_shared SHARED $<TARGET_OBJECTS:geo_objects>)
set_target_properties(geo_shared PROPERTIES OUTPUT_NAME geo VERSION ${PROJECT_VERSION}
                                            SOVERSION ${PROJECT_VERSION_MAJOR})
foreach(t geo geo_shared)
  target_include_directories(${t} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
endforeach()
target_link_libraries(geo PUBLIC ${GEO_PRIVATE_LIBS})
target_link_libraries(geo_shared PRIVATE ${GEO_PRIVATE_LIBS})
# The shared library exports the public API only: the functions the headers
# in include/geo/ declare, read from them at configure time (so a new public
# function needs no second list). Internal helpers (src/internal/*.h) and the
# C++ backends' template instances (CGAL, Boost, OpenMesh) stay local, so a
# program or a binding loading libgeo.so sees geo_* entry points and nothing
# it could bind to by mistake. The static library is left as it is.
file(GLOB GEO_PUBLIC_HEADERS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/include/geo/*.h)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${GEO_PUBLIC_HEADERS})
set(GEO_PUBLIC_SYMBOLS)
foreach(h ${GEO_PUBLIC_HEADERS})
  file(STRINGS ${h} lines REGEX "geo_[a-z0-9_]+\\(")
  foreach(line ${lines})
    string(REGEX MATCHALL "geo_[a-z0-9_]+\\(" calls "${line}")
    list(APPEND GEO_PUBLIC_SYMBOLS ${calls})
  endforeach()
endforeach()
list(TRANSFORM GEO_PUBLIC_SYMBOLS REPLACE "\\($" "")
list(REMOVE_DUPLICATES GEO_PUBLIC_SYMBOLS)
list(SORT GEO_PUBLIC_SYMBOLS)
string(JOIN ";\n  " GEO_PUBLIC_SYMBOLS_TEXT ${GEO_PUBLIC_SYMBOLS})
file(CONFIGURE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/libgeo.map
     CONTENT "{\n global:\n  ${GEO_PUBLIC_SYMBOLS_TEXT};\n local: *;\n};\n")
if(CMAKE_SYSTEM_NAME STREQUAL "Linux")
  target_link_options(geo_shared PRIVATE "LINKER:--version-script=${CMAKE_CURRENT_BINARY_DIR}/libgeo.map")
  set_target_properties(geo_shared PROPERTIES LINK_DEPENDS ${CMAKE_CURRENT_BINARY_DIR}/libgeo.map)
endif()
add_library(libgeo::geo ALIAS geo_shared)
add_library(libgeo::geo_static ALIAS geo)

# The build's GEO_HAVE_* definitions, for the CLI and tests that adapt to it.
set(GEO_PRIVATE_DEFINES ${GEO_PRIVATE_DEFINES} PARENT_SCOPE)
set(GEO_BACKENDS ${GEO_BACKENDS} PARENT_SCOPE)

# The one door into the library's internals: tests of internal helpers (the
# float text conversion) link this target to include "internal/NAME.h";
# nothing else reaches into src/.
add_library(geo_internal_test INTERFACE)
target_include_directories(geo_internal_test INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(geo_internal_test INTERFACE geo)

# ---- install: headers, libraries, pkg-config, CMake package ----
install(DIRECTORY include/geo DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS geo geo_shared EXPORT libgeoTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(EXPORT libgeoTargets NAMESPACE libgeo:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/libgeo)

include(CMakePackageConfigHelpers)
configure_package_config_file(libgeoConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/libgeoConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/libgeo)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/libgeoConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/libgeoConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/libgeoConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/libgeo)

list(TRANSFORM GEO_PRIVATE_LIBS PREPEND "-l" OUTPUT_VARIABLE GEO_PC_LIBS_PRIVATE)
string(JOIN " " GEO_PC_LIBS_PRIVATE ${GEO_PC_LIBS_PRIVATE})
# Relocatable: the prefix is found from the .pc file's own location.
file(RELATIVE_PATH GEO_PC_PREFIX_FROM_PCDIR "/${CMAKE_INSTALL_LIBDIR}/pkgconfig" "/")
string(REGEX REPLACE "/$" "" GEO_PC_PREFIX_FROM_PCDIR "${GEO_PC_PREFIX_FROM_PCDIR}")
configure_file(libgeo.pc.in ${CMAKE_CURRENT_BINARY_DIR}/libgeo.pc @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/libgeo.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
