# test_io_assimp compares the readers with assimp (Debian libassimp-dev); without
# it the test still checks that every sample file loads or fails cleanly.
pkg_check_modules(ASSIMP QUIET IMPORTED_TARGET assimp)
if(ASSIMP_FOUND)
  target_link_libraries(${name} PRIVATE PkgConfig::ASSIMP)
  target_compile_definitions(${name} PRIVATE GEO_TEST_HAVE_ASSIMP=1)
endif()
