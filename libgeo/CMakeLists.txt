# The C library: one source per public header under src/, the C++ shim
# files under shim/ only when their backend is enabled and installed.
file(GLOB GEO_C_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.c)
# Private helpers with code of their own (src/internal/), listed one by one.
list(APPEND GEO_C_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/src/internal/hash_table.c)
foreach(f lod lod_peer options setup quadric loop repair source_grid progressive pm_file)
  list(APPEND GEO_C_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/src/lod/${f}.c)
endforeach()
set(GEO_SHIM_SOURCES)
set(GEO_PRIVATE_LIBS m)   # plain library names, so the exported targets stay relocatable
set(GEO_PRIVATE_DEFINES)
set(GEO_PRIVATE_INCLUDES)

# Backends: each shim file is compiled only when its option is on and its
# package is found; the C code asks for it through GEO_HAVE_<NAME>.
macro(geo_backend NAME OPTION FILE)
  if(${OPTION} AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/shim/${FILE})
    list(APPEND GEO_SHIM_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/shim/${FILE})
    list(APPEND GEO_PRIVATE_DEFINES GEO_HAVE_${NAME}=1)
    set(GEO_HAVE_${NAME} ON)
  endif()
endmacro()

add_library(geo_objects OBJECT ${GEO_C_SOURCES})

include(backends.cmake OPTIONAL)

if(GEO_SHIM_SOURCES)
  target_sources(geo_objects PRIVATE ${GEO_SHIM_SOURCES})
  list(APPEND GEO_PRIVATE_LIBS stdc++)
  # GCC 12 reports maybe-uninitialized inside CGAL/Boost/Eigen templates once
  # the sanitizers change inlining; the reports are in those headers, not ours.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    set_property(SOURCE ${GEO_SHIM_SOURCES} APPEND PROPERTY COMPILE_OPTIONS -Wno-maybe-uninitialized)
  endif()
endif()

set_target_properties(geo_objects PROPERTIES POSITION_INDEPENDENT_CODE ON C_VISIBILITY_PRESET default)
target_include_directories(geo_objects
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src ${GEO_PRIVATE_INCLUDES})
target_compile_definitions(geo_objects PRIVATE ${GEO_PRIVATE_DEFINES})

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
add_library(libgeo::geo ALIAS geo_shared)
add_library(libgeo::geo_static ALIAS geo)

# Private include dirs and definitions for the tests that look inside.
set(GEO_PRIVATE_DEFINES ${GEO_PRIVATE_DEFINES} PARENT_SCOPE)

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
