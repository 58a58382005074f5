# sph_common: header-only plain data shared by every module (errors, snapshots, images, render
# settings). It depends on nothing but the standard library.
add_library(sph_common INTERFACE)
target_include_directories(sph_common INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(sph_common INTERFACE cxx_std_20)
