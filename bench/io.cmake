# Peers of bench_io: tinyobjloader and assimp (Debian libtinyobjloader-dev,
# libassimp-dev). The bench also runs the `geo` binary end to end.
find_package(tinyobjloader CONFIG REQUIRED)
pkg_check_modules(ASSIMP REQUIRED IMPORTED_TARGET assimp)
target_link_libraries(${GEO_BENCH_TARGET} PRIVATE tinyobjloader::tinyobjloader PkgConfig::ASSIMP)
target_compile_definitions(${GEO_BENCH_TARGET} PRIVATE "GEO_CLI_PATH=\"$<TARGET_FILE:geo_cli>\"")
add_dependencies(${GEO_BENCH_TARGET} geo_cli)
