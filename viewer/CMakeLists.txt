# The GL renderer (headless `geo render`, and the core `geo-view` builds on):
# the target geo_render, which cli/CMakeLists.txt links when it exists.
# Only headers are needed at build time: libEGL and libOSMesa are opened at
# run time, so no GL library is linked (see gl.h for why that matters).
find_path(GEO_EGL_INCLUDE_DIR EGL/egl.h)
find_path(GEO_OSMESA_INCLUDE_DIR GL/osmesa.h)
find_path(GEO_GLCOREARB_INCLUDE_DIR GL/glcorearb.h)
if(NOT GEO_EGL_INCLUDE_DIR OR NOT GEO_OSMESA_INCLUDE_DIR OR NOT GEO_GLCOREARB_INCLUDE_DIR)
  message(STATUS "libgeo: EGL, OSMesa or glcorearb headers not found: renderer disabled")
  return()
endif()

add_library(geo_render STATIC renderer.c headless.c materials.c)
target_include_directories(geo_render
  PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}
  PRIVATE ${GEO_EGL_INCLUDE_DIR} ${GEO_OSMESA_INCLUDE_DIR})
target_link_libraries(geo_render PUBLIC geo ${CMAKE_DL_LIBS})

# geo-view: the interactive viewer, when GLFW is installed. GLFW opens libGL
# itself at run time; nothing here links it.
pkg_check_modules(GEO_GLFW QUIET glfw3)
if(GEO_GLFW_FOUND)
  add_executable(geo_view view.c pick.c overlay.c font.c progressive.c cluster.c)
  set_target_properties(geo_view PROPERTIES OUTPUT_NAME geo-view)
  target_include_directories(geo_view PRIVATE ${GEO_GLFW_INCLUDE_DIRS})
  # A thread makes the reduced mesh while the full one is already shown.
  find_package(Threads REQUIRED)
  target_link_libraries(geo_view PRIVATE geo_render ${GEO_GLFW_LIBRARIES} Threads::Threads)
  install(TARGETS geo_view RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
else()
  message(STATUS "libgeo: GLFW not found: geo-view disabled")
endif()
