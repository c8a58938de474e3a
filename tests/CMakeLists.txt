# Unit tests: every tests/test_MODULE.c is a cmocka executable run by ctest.
# CLI tests: every tests/cli/test_NAME.sh runs with $GEO pointing at the binary.
# Data: GEO_SHARED_DATA (../shared/data beside the checkout) and the Debian
# data packages; tests that need them skip with a message when absent.
pkg_check_modules(CMOCKA REQUIRED IMPORTED_TARGET cmocka)

get_filename_component(GEO_SHARED_DATA "${PROJECT_SOURCE_DIR}/../shared/data" ABSOLUTE)
set(GEO_TEST_ENV
  "GEO=$<TARGET_FILE:geo_cli>"
  "GEO_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
  "GEO_BUILD_DIR=${PROJECT_BINARY_DIR}"
  "GEO_TEST_SANITIZE=$<BOOL:${GEO_SANITIZE}>"
  "GEO_SHARED_DATA=${GEO_SHARED_DATA}"
  "GEO_TEST_TMP=${CMAKE_CURRENT_BINARY_DIR}/tmp"
  "ASSIMP_MODELS=/usr/share/assimp/models"
  "CGAL_DATA_TAR=/usr/share/doc/libcgal-dev/data.tar.gz")
file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/tmp)

add_library(geo_testutil STATIC testutil.c)
target_include_directories(geo_testutil PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(geo_testutil PUBLIC geo PkgConfig::CMOCKA)

file(GLOB GEO_UNIT_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.c)
foreach(src ${GEO_UNIT_TESTS})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/libgeo/src)
  target_compile_definitions(${name} PRIVATE ${GEO_PRIVATE_DEFINES})
  target_link_libraries(${name} PRIVATE geo_testutil)
  include(${CMAKE_CURRENT_SOURCE_DIR}/${name}.cmake OPTIONAL) # extra links (e.g. a peer library) for one test
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES ENVIRONMENT "${GEO_TEST_ENV}" SKIP_RETURN_CODE 77 TIMEOUT 900)
endforeach()

file(GLOB GEO_CLI_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_*.sh)
foreach(src ${GEO_CLI_TESTS})
  get_filename_component(name ${src} NAME_WE)
  add_test(NAME cli_${name} COMMAND bash ${src})
  set_tests_properties(cli_${name} PROPERTIES ENVIRONMENT "${GEO_TEST_ENV}" SKIP_RETURN_CODE 77 TIMEOUT 900)
endforeach()

include(extra.cmake OPTIONAL)
