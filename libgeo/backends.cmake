# External libraries the C modules and shim files use. Each module adds its
# own block here; keep C++ heavy headers (CGAL) inside shim files only. Every
# backend block ends in exactly one geo_backend() call (libgeo/CMakeLists.txt),
# whether its option is on or off.

# CGAL (header-only on Debian, libcgal-dev; needs gmp and mpfr): exact
# predicates, constrained Delaunay triangulation and corefinement booleans,
# all in shim/cgal.cpp, the one CGAL translation unit.
set(GEO_CGAL_FOUND OFF)
if(GEO_WITH_CGAL)
  find_path(GEO_CGAL_INCLUDE_DIR CGAL/version.h)
  find_library(GEO_GMP_LIBRARY gmp)
  find_library(GEO_MPFR_LIBRARY mpfr)
  if(GEO_CGAL_INCLUDE_DIR AND GEO_GMP_LIBRARY AND GEO_MPFR_LIBRARY)
    set(GEO_CGAL_FOUND ON)
    list(APPEND GEO_PRIVATE_LIBS mpfr gmp)
    list(APPEND GEO_PRIVATE_INCLUDES ${GEO_CGAL_INCLUDE_DIR})
    # interval arithmetic behind the exact predicates needs the rounding
    # mode honoured; CGAL's own build adds the same flag
    set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/shim/cgal.cpp PROPERTIES COMPILE_OPTIONS "-frounding-math")
  else()
    message(WARNING "GEO_WITH_CGAL: CGAL, gmp or mpfr not found; building without the CGAL backend")
  endif()
endif()
geo_backend(CGAL GEO_CGAL_FOUND cgal.cpp cgal_missing.c)

# CGAL packages built on Eigen, in one shim file: parameterization (LSCM)
# and Surface_mesh_simplification with the Garland-Heckbert policies (the
# CGAL peer simplifier of geo/lod_peer.h).
set(GEO_CGAL_UV_FOUND OFF)
if(GEO_WITH_CGAL)
  find_package(CGAL QUIET)
  find_package(Eigen3 3.3 QUIET NO_MODULE)
  if(CGAL_FOUND AND TARGET Eigen3::Eigen)
    set(GEO_CGAL_UV_FOUND ON)
    list(APPEND GEO_PRIVATE_DEFINES GEO_HAVE_CGAL_LOD=1)
    target_link_libraries(geo_objects PRIVATE CGAL::CGAL Eigen3::Eigen)
    list(APPEND GEO_PRIVATE_LIBS gmp mpfr)
  endif()
endif()
geo_backend(CGAL_UV GEO_CGAL_UV_FOUND cgal_uv.cpp cgal_uv_missing.c)

# FFTW (single precision) for FFT terrain synthesis and spectral analysis;
# the threads library provides fftwf_make_planner_thread_safe.
pkg_check_modules(GEO_FFTW3F QUIET fftw3f)
find_library(GEO_FFTW3F_THREADS_LIB fftw3f_threads)
if(GEO_FFTW3F_FOUND AND GEO_FFTW3F_THREADS_LIB)
  list(APPEND GEO_PRIVATE_LIBS fftw3f_threads fftw3f pthread)
  list(APPEND GEO_PRIVATE_INCLUDES ${GEO_FFTW3F_INCLUDE_DIRS})
  list(APPEND GEO_PRIVATE_DEFINES GEO_HAVE_FFTW=1)
  set(GEO_HAVE_FFTW ON)
else()
  message(STATUS "libgeo: FFTW (fftw3f + fftw3f_threads) not found: FFT terrain disabled")
endif()

# libpng for PNG image output and input.
pkg_check_modules(GEO_LIBPNG QUIET libpng)
if(GEO_LIBPNG_FOUND)
  list(APPEND GEO_PRIVATE_LIBS png16 z)
  list(APPEND GEO_PRIVATE_INCLUDES ${GEO_LIBPNG_INCLUDE_DIRS})
  list(APPEND GEO_PRIVATE_DEFINES GEO_HAVE_PNG=1)
  set(GEO_HAVE_PNG ON)
else()
  message(STATUS "libgeo: libpng not found: PNG output disabled")
endif()

# OpenSubdiv (Debian libosd-dev): Far uniform refinement behind
# geo_mesh_subdivide. The C Loop / Catmull-Clark implementation covers builds
# without it.
set(GEO_OPENSUBDIV_FOUND OFF)
if(GEO_WITH_OPENSUBDIV)
  find_path(GEO_OPENSUBDIV_INCLUDE opensubdiv/far/topologyRefiner.h)
  find_library(GEO_OPENSUBDIV_LIBRARY osdCPU)
  if(GEO_OPENSUBDIV_INCLUDE AND GEO_OPENSUBDIV_LIBRARY)
    set(GEO_OPENSUBDIV_FOUND ON)
    list(APPEND GEO_PRIVATE_INCLUDES ${GEO_OPENSUBDIV_INCLUDE})
    list(APPEND GEO_PRIVATE_LIBS osdCPU)
  else()
    message(STATUS "OpenSubdiv not found (libosd-dev): geo subdivide uses its C implementation")
  endif()
endif()
geo_backend(OPENSUBDIV GEO_OPENSUBDIV_FOUND opensubdiv.cpp opensubdiv_missing.c)

# Draco compression (libdraco-dev): its own shim file.
set(GEO_DRACO_FOUND OFF)
if(GEO_WITH_DRACO)
  find_path(GEO_DRACO_INCLUDE_DIR draco/compression/decode.h)
  find_library(GEO_DRACO_LIBRARY draco)
  if(GEO_DRACO_INCLUDE_DIR AND GEO_DRACO_LIBRARY)
    set(GEO_DRACO_FOUND ON)
    list(APPEND GEO_PRIVATE_INCLUDES ${GEO_DRACO_INCLUDE_DIR})
    list(APPEND GEO_PRIVATE_LIBS draco)
  else()
    message(STATUS "libdraco not found: building without Draco (apt-get install libdraco-dev)")
  endif()
endif()
geo_backend(DRACO GEO_DRACO_FOUND draco.cpp draco_missing.c)

# OpenMesh (libopenmesh-dev): its Decimater is the first peer simplifier of
# geo/lod_peer.h, in shim/openmesh_lod.cpp.
set(GEO_OPENMESH_FOUND OFF)
if(GEO_WITH_OPENMESH)
  find_path(GEO_OPENMESH_INCLUDE_DIR OpenMesh/Tools/Decimater/DecimaterT.hh)
  find_library(GEO_OPENMESH_CORE_LIBRARY OpenMeshCore)
  find_library(GEO_OPENMESH_TOOLS_LIBRARY OpenMeshTools)
  if(GEO_OPENMESH_INCLUDE_DIR AND GEO_OPENMESH_CORE_LIBRARY AND GEO_OPENMESH_TOOLS_LIBRARY)
    set(GEO_OPENMESH_FOUND ON)
    list(APPEND GEO_PRIVATE_INCLUDES ${GEO_OPENMESH_INCLUDE_DIR})
    list(APPEND GEO_PRIVATE_LIBS OpenMeshTools OpenMeshCore)
    set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/shim/openmesh_lod.cpp PROPERTIES
                                COMPILE_DEFINITIONS _USE_MATH_DEFINES)
  else()
    message(STATUS "OpenMesh not found (libopenmesh-dev): building without the OpenMesh simplification peer")
  endif()
endif()
geo_backend(OPENMESH GEO_OPENMESH_FOUND openmesh_lod.cpp openmesh_lod_missing.c)

# glTF 2.0 (jansson, Debian libjansson-dev, for the JSON): the reader is C,
# so its sources join the library when the package is found and
# gltf_missing.c stands in otherwise, as a shim's *_missing.c does.
set(GEO_GLTF_FOUND OFF)
if(GEO_WITH_GLTF)
  pkg_check_modules(GEO_JANSSON QUIET jansson)
  if(GEO_JANSSON_FOUND)
    set(GEO_GLTF_FOUND ON)
    list(APPEND GEO_PRIVATE_INCLUDES ${GEO_JANSSON_INCLUDE_DIRS})
    list(APPEND GEO_PRIVATE_LIBS jansson)
    # EXT_meshopt_compression through meshoptimizer's decoders and filters
    # (Debian libmeshoptimizer-dev); without it the extension is refused.
    find_path(GEO_MESHOPT_INCLUDE_DIR meshoptimizer.h)
    find_library(GEO_MESHOPT_LIBRARY meshoptimizer)
    if(GEO_MESHOPT_INCLUDE_DIR AND GEO_MESHOPT_LIBRARY)
      list(APPEND GEO_PRIVATE_DEFINES GEO_HAVE_MESHOPT=1)
      list(APPEND GEO_PRIVATE_INCLUDES ${GEO_MESHOPT_INCLUDE_DIR})
      list(APPEND GEO_PRIVATE_LIBS meshoptimizer)
    else()
      message(STATUS "meshoptimizer not found (libmeshoptimizer-dev): glTF files using EXT_meshopt_compression are refused")
    endif()
  else()
    message(STATUS "jansson not found (libjansson-dev): building without the glTF reader")
  endif()
endif()
if(GEO_GLTF_FOUND)
  list(APPEND GEO_BACKEND_SOURCES ${GEO_GLTF_SOURCES})
  list(APPEND GEO_PRIVATE_DEFINES GEO_HAVE_GLTF=1)
  set(GEO_HAVE_GLTF ON)
  list(APPEND GEO_BACKENDS "GLTF=ON")
else()
  list(APPEND GEO_BACKEND_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/src/gltf_missing.c)
  set(GEO_HAVE_GLTF OFF)
  list(APPEND GEO_BACKENDS "GLTF=OFF")
endif()
