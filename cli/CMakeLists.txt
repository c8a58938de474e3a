# `geo`: one executable, one file per subcommand. Every cli/cmd_NAME.c defines
# `const geo_cli_command geo_cli_cmd_NAME`; the command table is generated
# from the file list, so adding a subcommand touches no shared file.
file(GLOB GEO_CLI_COMMANDS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.c)
list(SORT GEO_CLI_COMMANDS)
set(GEO_CLI_TABLE "")
foreach(src ${GEO_CLI_COMMANDS})
  get_filename_component(name ${src} NAME_WE)
  string(REGEX REPLACE "^cmd_" "" name ${name})
  string(APPEND GEO_CLI_TABLE "GEO_CLI_COMMAND(${name})\n")
endforeach()
file(CONFIGURE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/commands.inc CONTENT "${GEO_CLI_TABLE}")

add_executable(geo_cli main.c cli.c ${GEO_CLI_COMMANDS})
set_target_properties(geo_cli PROPERTIES OUTPUT_NAME geo)
target_include_directories(geo_cli PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR})
target_compile_definitions(geo_cli PRIVATE ${GEO_PRIVATE_DEFINES})
target_link_libraries(geo_cli PRIVATE geo)
# `geo render` and `geo demo --render` use the GL renderer the viewer
# directory builds (added before this one); without it they report it.
if(TARGET geo_render)
  target_link_libraries(geo_cli PRIVATE geo_render)
  target_compile_definitions(geo_cli PRIVATE GEO_HAVE_RENDER=1)
endif()
install(TARGETS geo_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
