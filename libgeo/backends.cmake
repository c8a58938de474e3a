# External libraries the C modules and shim files use. Each module adds its
# own block here; keep C++ heavy headers (CGAL) inside shim files only.

# CGAL (header-only on Debian, libcgal-dev; needs gmp and mpfr): exact
# predicates, constrained Delaunay triangulation and corefinement booleans,
# all in shim/cgal.cpp, the one CGAL translation unit.
if(GEO_WITH_CGAL)
  find_path(GEO_CGAL_INCLUDE_DIR CGAL/version.h)
  find_library(GEO_GMP_LIBRARY gmp)
  find_library(GEO_MPFR_LIBRARY mpfr)
  if(GEO_CGAL_INCLUDE_DIR AND GEO_GMP_LIBRARY AND GEO_MPFR_LIBRARY)
    geo_backend(CGAL GEO_WITH_CGAL cgal.cpp)
    list(APPEND GEO_PRIVATE_LIBS mpfr gmp)
    list(APPEND GEO_PRIVATE_INCLUDES ${GEO_CGAL_INCLUDE_DIR})
    # interval arithmetic behind the exact predicates needs the rounding
    # mode honoured; CGAL's own build adds the same flag
    set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/shim/cgal.cpp PROPERTIES COMPILE_OPTIONS "-frounding-math")
  else()
    message(WARNING "GEO_WITH_CGAL: CGAL, gmp or mpfr not found; building without the CGAL backend")
  endif()
endif()
