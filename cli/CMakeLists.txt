# `geo`: one executable, one file per subcommand. Every cli/cmd_NAME.c defines
# `const geo_cli_command geo_cli_cmd_NAME`; the command table is generated
# from this list (sorted, as `geo --help` prints it), so adding a subcommand
# is one line here and no other shared file.
set(GEO_CLI_COMMAND_NAMES
  batch
  bsp
  compare
  compress
  convert
  csg
  curve
  demo
  fractal
  info
  normals
  pn
  render
  shape
  simplify
  subdivide
  terrain
  tessellate
  triangulate
  uv)
set(GEO_CLI_COMMANDS)
set(GEO_CLI_TABLE "")
foreach(name ${GEO_CLI_COMMAND_NAMES})
  list(APPEND GEO_CLI_COMMANDS cmd_${name}.c)
  string(APPEND GEO_CLI_TABLE "GEO_CLI_COMMAND(${name})\n")
endforeach()
file(CONFIGURE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/commands.inc CONTENT "${GEO_CLI_TABLE}")

add_executable(geo_cli main.c cli.c demo_inputs.c ${GEO_CLI_COMMANDS} batch_jobs.c batch_journal.c batch_pool.c)
set_target_properties(geo_cli PROPERTIES OUTPUT_NAME geo)
target_include_directories(geo_cli PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR})
target_compile_definitions(geo_cli PRIVATE ${GEO_PRIVATE_DEFINES})
target_link_libraries(geo_cli PRIVATE geo)
# `geo demo` finds the project's data/ from the executable, or where the
# build was configured from and installs to; zlib reads Debian's .tar.gz data.
target_compile_definitions(geo_cli PRIVATE GEO_SOURCE_DATA_DIR="${PROJECT_SOURCE_DIR}/data"
                                           GEO_INSTALL_DATA_DIR="${CMAKE_INSTALL_FULL_DATADIR}/libgeo")
find_package(ZLIB REQUIRED)
target_link_libraries(geo_cli PRIVATE ZLIB::ZLIB)
# `geo render` and `geo demo --render` use the GL renderer the viewer
# directory builds (added before this one); without it they report it.
if(TARGET geo_render)
  target_link_libraries(geo_cli PRIVATE geo_render)
  target_compile_definitions(geo_cli PRIVATE GEO_HAVE_RENDER=1)
endif()
# `geo batch` across MPI ranks (GEO_WITH_MPI, Debian libopenmpi-dev): only
# batch_mpi.c sees mpi.h; without MPI the same command runs on one machine.
if(GEO_WITH_MPI)
  find_package(MPI COMPONENTS C)
  if(MPI_C_FOUND)
    target_sources(geo_cli PRIVATE batch_mpi.c)
    target_link_libraries(geo_cli PRIVATE MPI::MPI_C)
    target_compile_definitions(geo_cli PRIVATE GEO_HAVE_MPI=1)
  else()
    message(STATUS "geo batch: MPI not found (Debian libopenmpi-dev): it runs on one machine only")
  endif()
endif()
install(TARGETS geo_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
