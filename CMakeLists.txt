cmake_minimum_required(VERSION 3.20)
project(libgeo VERSION 0.1.0 LANGUAGES C CXX)

option(GEO_WITH_CGAL "Build the CGAL shim (exact predicates, CDT, booleans, simplification)" ON)
option(GEO_WITH_OPENMESH "Build the OpenMesh shim (decimater cross-check)" ON)
option(GEO_WITH_OPENSUBDIV "Build the OpenSubdiv shim (subdivision surfaces)" ON)
option(GEO_WITH_DRACO "Build the Draco shim (compression)" ON)
option(GEO_WITH_GLTF "Build the glTF 2.0 reader (needs jansson, libjansson-dev)" ON)
option(GEO_WITH_VIEWER "Build geo-view and the GL renderer" ON)
option(GEO_WITH_MPI "Run geo batch across MPI ranks when MPI is found (Debian libopenmpi-dev)" ON)
option(GEO_WITH_PYTHON "Install the Python package geo (python/, ctypes over libgeo.so) and test it" ON)
option(GEO_BUILD_TESTS "Build the test suite" ON)
option(GEO_WERROR "Treat warnings as errors" ON)
option(GEO_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(GEO_SANITIZE_THREAD "Build with ThreadSanitizer (for tests/test_threads.c)" OFF)
option(GEO_FUZZ "Build the libFuzzer targets in tests/fuzz (needs clang)" OFF)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

include(GNUInstallDirs)

# Warnings are errors; C also gets -Wpedantic. FMA contraction is off so that
# seeded generators give the same bits at every optimisation level.
set(GEO_WARNINGS -Wall -Wextra)
if(GEO_WERROR)
  list(APPEND GEO_WARNINGS -Werror)
endif()
add_compile_options(
  "$<$<COMPILE_LANGUAGE:C>:${GEO_WARNINGS};-Wpedantic>"
  "$<$<COMPILE_LANGUAGE:CXX>:${GEO_WARNINGS}>"
  -ffp-contract=off)
if(GEO_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

if(GEO_SANITIZE_THREAD)
  if(GEO_SANITIZE)
    message(FATAL_ERROR "GEO_SANITIZE_THREAD and GEO_SANITIZE exclude each other: use two build dirs")
  endif()
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()

find_package(PkgConfig REQUIRED)

add_subdirectory(libgeo)
# The viewer directory comes first: it defines the renderer library the CLI links.
if(GEO_WITH_VIEWER)
  add_subdirectory(viewer)
endif()
add_subdirectory(cli)
# The Python package: pure Python over the shared library (python/README.md).
if(GEO_WITH_PYTHON)
  add_subdirectory(python)
endif()
# The project's own assets (README: data/), which `geo demo` reads.
install(DIRECTORY data/ DESTINATION ${CMAKE_INSTALL_DATADIR}/libgeo)
if(GEO_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(GEO_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
add_subdirectory(bench EXCLUDE_FROM_ALL)
