# Project-wide warning and sanitizer flags, applied through an interface target.
add_library(sph_warnings INTERFACE)
target_compile_options(sph_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                                              -Wno-sign-conversion)
if(SPH_WARNINGS_AS_ERRORS)
    target_compile_options(sph_warnings INTERFACE -Werror)
endif()
if(SPH_SANITIZE)
    string(REPLACE "," ";" _sanitizers "${SPH_SANITIZE}")
    foreach(s IN LISTS _sanitizers)
        add_compile_options(-fsanitize=${s} -fno-omit-frame-pointer)
        add_link_options(-fsanitize=${s})
    endforeach()
endif()
