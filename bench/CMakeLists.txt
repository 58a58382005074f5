if(SPH_BUILD_RENDER)
    add_subdirectory(render)
endif()
