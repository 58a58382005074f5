# sph_render: headless particle rendering (OSMesa + OpenGL 3.3 core), colour maps, text overlays
# (FreeType + fontconfig) and figure sheets.
add_library(sph_render STATIC
    src/colormap.cpp
    src/gl_context.cpp
    src/text.cpp
    src/renderer.cpp
    src/field.cpp
    src/field_pass.cpp
    src/figure.cpp)
target_include_directories(sph_render PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(sph_render
    PUBLIC sph_common
    PRIVATE PkgConfig::OSMESA PkgConfig::FREETYPE PkgConfig::FONTCONFIG sph_warnings)
