# test_mesh_order checks the vertex cache order against meshoptimizer (Debian libmeshoptimizer-dev) when it is installed.
find_library(GEO_TEST_MESHOPT_LIB meshoptimizer)
if(GEO_TEST_MESHOPT_LIB)
  target_link_libraries(test_mesh_order PRIVATE ${GEO_TEST_MESHOPT_LIB} m)
  target_compile_definitions(test_mesh_order PRIVATE GEO_TEST_HAVE_MESHOPT=1)
endif()
