# Per-module additions to the test targets: every tests/cmake/*.cmake is
# included here (after the targets exist), so modules do not share one file.
file(GLOB GEO_TEST_EXTRAS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmake/*.cmake)
list(SORT GEO_TEST_EXTRAS)
foreach(extra ${GEO_TEST_EXTRAS})
  include(${extra})
endforeach()
