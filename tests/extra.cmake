# Test wiring the test_*.c glob cannot express.

# test_io_assimp compares the readers with assimp (Debian libassimp-dev); without
# it the test still checks that every sample file loads or fails cleanly.
if(TARGET test_io_assimp)
  pkg_check_modules(ASSIMP IMPORTED_TARGET assimp)
  if(ASSIMP_FOUND)
    target_link_libraries(test_io_assimp PRIVATE PkgConfig::ASSIMP)
    target_compile_definitions(test_io_assimp PRIVATE GEO_TEST_HAVE_ASSIMP=1)
  endif()
endif()
