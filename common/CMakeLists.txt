# sph_common: header-only plain data shared by every module (errors, snapshots, images, render
# settings). It depends on nothing but the standard library.
add_library(sph_common INTERFACE)
target_include_directories(sph_common INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(sph_common INTERFACE cxx_std_20)
# The OpenMP spin bound (sph/openmp_spinning.hpp), declared once in scripts/openmp_env.sh for the
# scripts and the programs alike.
set(_sph_openmp_env ${PROJECT_SOURCE_DIR}/scripts/openmp_env.sh)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${_sph_openmp_env})
file(STRINGS ${_sph_openmp_env} _sph_spin REGEX "^SPH_GOMP_SPINCOUNT=[0-9]+$")
if(NOT _sph_spin MATCHES "^SPH_GOMP_SPINCOUNT=([0-9]+)$")
    message(FATAL_ERROR "${_sph_openmp_env}: no line SPH_GOMP_SPINCOUNT=<digits>; it declares "
                        "the OpenMP spin bound every sphmovie process runs with")
endif()
target_compile_definitions(sph_common INTERFACE SPH_GOMP_SPINCOUNT="${CMAKE_MATCH_1}")
