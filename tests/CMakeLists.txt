# Every test is listed here, so a missing file stops the configure.
# Unit tests: each tests/NAME.c is a cmocka executable run by ctest.
# CLI tests: each tests/cli/NAME.sh runs with $GEO pointing at the binary.
# Data: GEO_SHARED_DATA (../shared/data beside the checkout) and the Debian
# data packages; tests that need them skip with a message when absent.
pkg_check_modules(CMOCKA REQUIRED IMPORTED_TARGET cmocka)

# The byte-identity hashes were recorded with every backend and the renderer.
set(GEO_TEST_ALL_BACKENDS 1)
if("${GEO_BACKENDS}" MATCHES "=OFF" OR NOT TARGET geo_render)
  set(GEO_TEST_ALL_BACKENDS 0)
endif()
get_filename_component(GEO_SHARED_DATA "${PROJECT_SOURCE_DIR}/../shared/data" ABSOLUTE)
set(GEO_TEST_ENV
  "GEO=$<TARGET_FILE:geo_cli>"
  "GEO_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
  "GEO_BUILD_DIR=${PROJECT_BINARY_DIR}"
  "GEO_TEST_SANITIZE=$<BOOL:${GEO_SANITIZE}>"
  "GEO_TEST_ALL_BACKENDS=${GEO_TEST_ALL_BACKENDS}"
  "GEO_SHARED_DATA=${GEO_SHARED_DATA}"
  "GEO_TEST_TMP=${CMAKE_CURRENT_BINARY_DIR}/tmp"
  "ASSIMP_MODELS=/usr/share/assimp/models"
  "CGAL_DATA_TAR=/usr/share/doc/libcgal-dev/data.tar.gz")
file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/tmp)

add_library(geo_testutil STATIC testutil.c)
target_include_directories(geo_testutil PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(geo_testutil PUBLIC geo PkgConfig::CMOCKA)

# The tests see libgeo through its public headers; the build's GEO_HAVE_*
# definitions tell them which backends to expect.
set(GEO_UNIT_TESTS
  test_alloc_faults
  test_bsp
  test_closest_point
  test_curve
  test_draco
  test_float_text
  test_formats
  test_fractal
  test_fuzz_regressions
  test_gltf
  test_gltf_assimp
  test_gltf_compress
  test_gltf_scene
  test_growable
  test_image
  test_io_assimp
  test_lod
  test_lod_peer
  test_mesh
  test_mesh_order
  test_noise
  test_obj
  test_patch
  test_polygon
  test_property
  test_render
  test_render_alpha
  test_render_normalmap
  test_render_pbr
  test_render_textures
  test_ring_crossings
  test_shapes
  test_sort
  test_subdivide
  test_terrain
  test_thread_pool
  test_threads
  test_uv
  test_vecmath
  test_viewer)
foreach(name ${GEO_UNIT_TESTS})
  add_executable(${name} ${name}.c)
  target_compile_definitions(${name} PRIVATE ${GEO_PRIVATE_DEFINES})
  target_link_libraries(${name} PRIVATE geo_testutil)
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES ENVIRONMENT "${GEO_TEST_ENV}" SKIP_RETURN_CODE 77 TIMEOUT 900)
endforeach()

# test_float_text, test_closest_point, test_growable, test_sort and
# test_ring_crossings check internal kernels (the float conversion, the
# closest point on a triangle, the growable-array step, the sort wrapper,
# the crossing-ring sweep): the tests that look inside the
# library, through libgeo's geo_internal_test target.
target_link_libraries(test_float_text PRIVATE geo_internal_test)
target_link_libraries(test_closest_point PRIVATE geo_internal_test)
target_link_libraries(test_growable PRIVATE geo_internal_test)
target_link_libraries(test_sort PRIVATE geo_internal_test)
target_link_libraries(test_ring_crossings PRIVATE geo_internal_test)
# test_thread_pool drives the worker pool itself (internal/thread_pool.h).
target_link_libraries(test_thread_pool PRIVATE geo_internal_test)
# test_gltf checks the accessor decoder inside the glTF reader, whose
# header includes jansson's.
target_link_libraries(test_gltf PRIVATE geo_internal_test)
# test_gltf_scene compares the bytes of the accessors kept verbatim (internal/gltf_io.h).
target_link_libraries(test_gltf_scene PRIVATE geo_internal_test)

# test_alloc_faults interposes the C library allocator (for this executable
# only) to catch calls that bypass the geo_allocator; libgeo is linked
# statically into it, so its references are wrapped too.
target_link_options(test_alloc_faults PRIVATE
  -Wl,--wrap=malloc -Wl,--wrap=calloc -Wl,--wrap=realloc -Wl,--wrap=free -Wl,--wrap=strdup)

# test_formats and test_io_assimp compare their counts with assimp's (Debian
# libassimp-dev) when present; without it they still check that every sample
# file loads or fails cleanly.
pkg_check_modules(ASSIMP QUIET IMPORTED_TARGET assimp)
if(ASSIMP_FOUND)
  foreach(name test_formats test_gltf_assimp test_gltf_compress test_gltf_scene test_io_assimp)
    target_link_libraries(${name} PRIVATE PkgConfig::ASSIMP)
    target_compile_definitions(${name} PRIVATE GEO_TEST_HAVE_ASSIMP=1)
  endforeach()
endif()

# test_mesh_order checks the vertex cache order against meshoptimizer (Debian
# libmeshoptimizer-dev) when it is installed.
find_library(GEO_TEST_MESHOPT_LIB meshoptimizer)
if(GEO_TEST_MESHOPT_LIB)
  target_link_libraries(test_mesh_order PRIVATE ${GEO_TEST_MESHOPT_LIB} m)
  target_compile_definitions(test_mesh_order PRIVATE GEO_TEST_HAVE_MESHOPT=1)
endif()

# test_render drives the GL renderer when it is built (GEO_WITH_VIEWER); otherwise it skips.
if(TARGET geo_render)
  target_link_libraries(test_render PRIVATE geo_render)
  target_compile_definitions(test_render PRIVATE GEO_TEST_HAVE_RENDER=1)
  target_link_libraries(test_render_textures PRIVATE geo_render)
  target_compile_definitions(test_render_textures PRIVATE GEO_TEST_HAVE_RENDER=1)
  foreach(name test_render_alpha test_render_normalmap test_render_pbr)
    target_link_libraries(${name} PRIVATE geo_render)
    target_compile_definitions(${name} PRIVATE GEO_TEST_HAVE_RENDER=1)
  endforeach()
endif()

find_package(Threads REQUIRED)
target_link_libraries(test_threads PRIVATE Threads::Threads)

# The viewer's GL-free modules (picking, the progressive-mesh reader, the
# bitmap font) are compiled into their test directly: they need no context.
target_sources(test_viewer PRIVATE ${PROJECT_SOURCE_DIR}/viewer/pick.c ${PROJECT_SOURCE_DIR}/viewer/progressive.c
                                   ${PROJECT_SOURCE_DIR}/viewer/font.c)
target_include_directories(test_viewer PRIVATE ${PROJECT_SOURCE_DIR}/viewer)

# Determinism across optimisation levels: terrain_bits writes the bits of
# every seeded generator; terrain_bits_o0 is the same program with libgeo's
# noise.c and terrain.c replaced by their -O0 copy (libgeo's geo_terrain_o0).
# The test fails unless both write the same bytes.
add_executable(terrain_bits terrain_bits.c)
target_compile_definitions(terrain_bits PRIVATE ${GEO_PRIVATE_DEFINES})
target_link_libraries(terrain_bits PRIVATE geo)
add_executable(terrain_bits_o0 terrain_bits.c $<TARGET_OBJECTS:geo_terrain_o0>)
target_compile_definitions(terrain_bits_o0 PRIVATE ${GEO_PRIVATE_DEFINES})
target_link_libraries(terrain_bits_o0 PRIVATE geo)
add_test(NAME test_terrain_o0
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/terrain_o0.sh $<TARGET_FILE:terrain_bits>
                 $<TARGET_FILE:terrain_bits_o0> ${CMAKE_CURRENT_BINARY_DIR}/tmp/terrain_o0)
set_tests_properties(test_terrain_o0 PROPERTIES TIMEOUT 900)

set(GEO_CLI_TESTS
  test_batch
  test_bsp
  test_checked_input
  test_compress
  test_curve
  test_degenerate
  test_demo
  test_faults
  test_formats
  test_gltf
  test_gltf_pack
  test_gltf_scene
  test_gltf_validator
  test_help
  test_identity
  test_install
  test_layers
  test_limits
  test_obj_refs
  test_output_targets
  test_output_temp
  test_render
  test_render_materials
  test_render_pbr
  test_shape
  test_simplify
  test_simplify_backends
  test_terrain
  test_texture_paths
  test_threads
  test_triangulate
  test_uv
  test_view)
foreach(name ${GEO_CLI_TESTS})
  set(script ${CMAKE_CURRENT_SOURCE_DIR}/cli/${name}.sh)
  # add_test takes any path, so check that the script is there now rather
  # than when the test runs.
  if(NOT EXISTS ${script})
    message(FATAL_ERROR "tests/CMakeLists.txt lists cli/${name}.sh, which does not exist")
  endif()
  add_test(NAME cli_${name} COMMAND bash ${script})
  set_tests_properties(cli_${name} PROPERTIES ENVIRONMENT "${GEO_TEST_ENV}" SKIP_RETURN_CODE 77 TIMEOUT 900)
endforeach()

# The Python package's pytest suite (python/tests), run by the interpreter
# python/CMakeLists.txt found (Debian's python3 with numpy and pytest), over
# the shared library and the CLI of this build. Without numpy or pytest, or
# with the package off, it skips (77) saying why.
get_filename_component(GEO_CC_PATH "${CMAKE_C_COMPILER}" ABSOLUTE)
set(GEO_PYTHON_TEST_ENV ${GEO_TEST_ENV}
  "GEO_LIBRARY=$<TARGET_FILE:geo_shared>"
  "PYTHONPATH=${PROJECT_SOURCE_DIR}/python"
  "PYTHONDONTWRITEBYTECODE=1"
  "GEO_C_COMPILER=${GEO_CC_PATH}"
  "CMAKE_COMMAND=${CMAKE_COMMAND}")
if(GEO_SANITIZE)
  # an instrumented libgeo.so in an uninstrumented interpreter needs the
  # runtime first; the interpreter's own allocations are not ours to report
  execute_process(COMMAND ${CMAKE_C_COMPILER} -print-file-name=libasan.so OUTPUT_VARIABLE GEO_ASAN_RUNTIME
                  OUTPUT_STRIP_TRAILING_WHITESPACE)
  list(APPEND GEO_PYTHON_TEST_ENV "LD_PRELOAD=${GEO_ASAN_RUNTIME}" "ASAN_OPTIONS=detect_leaks=0")
endif()
if(GEO_WITH_PYTHON AND GEO_PYTHON_EXECUTABLE AND GEO_PYTHON_HAVE_PYTEST)
  add_test(NAME python_geo
           COMMAND ${GEO_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider --basetemp=${CMAKE_CURRENT_BINARY_DIR}/tmp/pytest
                   ${PROJECT_SOURCE_DIR}/python/tests)
else()
  add_test(NAME python_geo COMMAND sh -c
           "echo 'python_geo: skipped: GEO_WITH_PYTHON is off or no python3 with numpy and pytest was found (apt-get install python3-numpy python3-pytest)'; exit 77")
endif()
set_tests_properties(python_geo PROPERTIES ENVIRONMENT "${GEO_PYTHON_TEST_ENV}" SKIP_RETURN_CODE 77 TIMEOUT 900)
