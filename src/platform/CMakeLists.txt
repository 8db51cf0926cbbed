add_library(conifer_platform STATIC gl_context.cpp egl_context.cpp osmesa_context.cpp window.cpp)
target_include_directories(conifer_platform PUBLIC "${CMAKE_SOURCE_DIR}/src")
target_link_libraries(conifer_platform PUBLIC conifer_core glad conifer_warnings
                      PRIVATE PkgConfig::EGL
                      PUBLIC glfw glm::glm)
if(CONIFER_WITH_OSMESA)
    target_link_libraries(conifer_platform PRIVATE PkgConfig::OSMESA)
    target_compile_definitions(conifer_platform PRIVATE CONIFER_HAVE_OSMESA=1)
endif()
