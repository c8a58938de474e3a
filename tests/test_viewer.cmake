# The viewer's GL-free modules (picking, the progressive-mesh reader, the
# bitmap font) are compiled into their test directly: they need no context.
target_sources(test_viewer PRIVATE ${PROJECT_SOURCE_DIR}/viewer/pick.c ${PROJECT_SOURCE_DIR}/viewer/progressive.c
                                   ${PROJECT_SOURCE_DIR}/viewer/font.c)
target_include_directories(test_viewer PRIVATE ${PROJECT_SOURCE_DIR}/viewer)
