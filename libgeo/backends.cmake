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
