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

set(GEO_CLI_SOURCES main.c cli.c demo_inputs.c ${GEO_CLI_COMMANDS} batch_jobs.c batch_journal.c batch_pool.c)
# What every build of the command shares.
function(geo_cli_setup target)
  target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR})
  target_compile_definitions(${target} PRIVATE ${GEO_PRIVATE_DEFINES})
  target_link_libraries(${target} PRIVATE geo)
  # `geo demo` finds the project's data/ from the executable, or where the
  # build was configured from and installs to; zlib reads Debian's .tar.gz data.
  target_compile_definitions(${target} PRIVATE GEO_SOURCE_DATA_DIR="${PROJECT_SOURCE_DIR}/data"
                                               GEO_INSTALL_DATA_DIR="${CMAKE_INSTALL_FULL_DATADIR}/libgeo")
  target_link_libraries(${target} PRIVATE ZLIB::ZLIB)
  # `geo render` and `geo demo --render` use the GL renderer the viewer
  # directory builds (added before this one); without it they report it.
  if(TARGET geo_render)
    target_link_libraries(${target} PRIVATE geo_render)
    target_compile_definitions(${target} PRIVATE GEO_HAVE_RENDER=1)
  endif()
endfunction()
find_package(ZLIB REQUIRED)
add_executable(geo_cli ${GEO_CLI_SOURCES})
set_target_properties(geo_cli PROPERTIES OUTPUT_NAME geo)
geo_cli_setup(geo_cli)
# `geo batch` across MPI ranks (GEO_WITH_MPI, Debian libopenmpi-dev): only
# batch_mpi.c sees mpi.h, and only geo-mpi, which `geo batch` runs in its
# place under an MPI launcher, links MPI, so that no other command pays for
# loading its libraries. Without MPI the command runs on one machine.
if(GEO_WITH_MPI)
  find_package(MPI COMPONENTS C)
  if(MPI_C_FOUND)
    add_executable(geo_cli_mpi ${GEO_CLI_SOURCES} batch_mpi.c)
    set_target_properties(geo_cli_mpi PROPERTIES OUTPUT_NAME geo-mpi)
    geo_cli_setup(geo_cli_mpi)
    target_link_libraries(geo_cli_mpi PRIVATE MPI::MPI_C)
    target_compile_definitions(geo_cli_mpi PRIVATE GEO_HAVE_MPI=1)
    target_compile_definitions(geo_cli PRIVATE GEO_MPI_EXECUTABLE="geo-mpi")
    add_dependencies(geo_cli geo_cli_mpi)
    install(TARGETS geo_cli_mpi RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  else()
    message(STATUS "geo batch: MPI not found (Debian libopenmpi-dev): it runs on one machine only")
  endif()
endif()
install(TARGETS geo_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
