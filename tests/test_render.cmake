# test_render drives the GL renderer when it is built (GEO_WITH_VIEWER); otherwise it skips.
if(TARGET geo_render)
  target_link_libraries(test_render PRIVATE geo_render)
  target_compile_definitions(test_render PRIVATE GEO_TEST_HAVE_RENDER=1)
endif()
