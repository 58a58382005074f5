# sph_media: image and movie files (PNG, MP4, GIF) and image comparison for regression tests.
add_library(sph_media STATIC
    src/png.cpp
    src/video.cpp
    src/gif.cpp
    src/compare.cpp
    src/resize.cpp
    src/av_output.cpp)
target_include_directories(sph_media PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(sph_media PUBLIC sph_common PRIVATE PNG::PNG PkgConfig::LIBAV sph_libyuv sph_warnings)
