# External libraries the C modules and shim files use. Each module adds its
# own block here; keep C++ heavy headers (CGAL) inside shim files only.

# CGAL parameterization (LSCM): header-only CGAL + Eigen, in its own shim file.
if(GEO_WITH_CGAL)
  find_package(CGAL QUIET)
  find_package(Eigen3 3.3 QUIET NO_MODULE)
  if(CGAL_FOUND AND TARGET Eigen3::Eigen)
    geo_backend(CGAL_UV GEO_WITH_CGAL cgal_uv.cpp)
    target_link_libraries(geo_objects PRIVATE CGAL::CGAL Eigen3::Eigen)
    list(APPEND GEO_PRIVATE_LIBS gmp mpfr)
  endif()
endif()

# Draco compression (libdraco-dev): its own shim file.
if(GEO_WITH_DRACO)
  find_path(GEO_DRACO_INCLUDE_DIR draco/compression/decode.h)
  find_library(GEO_DRACO_LIBRARY draco)
  if(GEO_DRACO_INCLUDE_DIR AND GEO_DRACO_LIBRARY)
    geo_backend(DRACO GEO_WITH_DRACO draco.cpp)
    list(APPEND GEO_PRIVATE_INCLUDES ${GEO_DRACO_INCLUDE_DIR})
    list(APPEND GEO_PRIVATE_LIBS draco)
  else()
    message(STATUS "libdraco not found: building without Draco (apt-get install libdraco-dev)")
  endif()
endif()
