# bench_formats compares with assimp (Debian libassimp-dev).
pkg_check_modules(ASSIMP REQUIRED IMPORTED_TARGET assimp)
target_link_libraries(${GEO_BENCH_TARGET} PRIVATE PkgConfig::ASSIMP)
