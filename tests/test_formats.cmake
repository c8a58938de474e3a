# test_formats compares its counts with assimp's (Debian libassimp-dev) when present.
pkg_check_modules(ASSIMP QUIET IMPORTED_TARGET assimp)
if(ASSIMP_FOUND)
  target_link_libraries(test_formats PRIVATE PkgConfig::ASSIMP)
  target_compile_definitions(test_formats PRIVATE GEO_TEST_HAVE_ASSIMP=1)
endif()
