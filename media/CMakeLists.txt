add_library(sph_media INTERFACE)
target_link_libraries(sph_media INTERFACE sph_common)
