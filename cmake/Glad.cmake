# Generate a GL 4.5 core loader with glad2 at configure time, from the specification
# shipped with python3-glad (--reproducible: no network).
find_program(GLAD_EXECUTABLE glad REQUIRED)
set(GLAD_OUT "${CMAKE_BINARY_DIR}/glad")
# GL_ARB_shader_draw_parameters and GL_ARB_indirect_parameters: the GPU-driven level frames
# (render/gpu_lod.hpp), used where the driver has them.
set(GLAD_EXTENSIONS "GL_KHR_debug,GL_ARB_pipeline_statistics_query,GL_ARB_timer_query,GL_ARB_shader_draw_parameters,GL_ARB_indirect_parameters")
# Regenerated when the extension list changes (an older build directory keeps its loader
# otherwise): the list is stamped beside the loader.
set(GLAD_STAMP "${GLAD_OUT}/extensions.txt")
if(EXISTS "${GLAD_STAMP}")
    file(READ "${GLAD_STAMP}" glad_stamped)
else()
    set(glad_stamped "")
endif()
if(NOT EXISTS "${GLAD_OUT}/src/gl.c" OR NOT glad_stamped STREQUAL GLAD_EXTENSIONS)
    execute_process(
        COMMAND "${GLAD_EXECUTABLE}" --api gl:core=4.5 --extensions ${GLAD_EXTENSIONS}
                --out-path "${GLAD_OUT}" --quiet --reproducible c
        RESULT_VARIABLE glad_result OUTPUT_QUIET ERROR_VARIABLE glad_error)
    if(NOT glad_result EQUAL 0)
        message(FATAL_ERROR "glad failed to generate the GL loader: ${glad_error}")
    endif()
    file(WRITE "${GLAD_STAMP}" "${GLAD_EXTENSIONS}")
endif()
add_library(glad STATIC "${GLAD_OUT}/src/gl.c")
target_include_directories(glad SYSTEM PUBLIC "${GLAD_OUT}/include")
set_target_properties(glad PROPERTIES POSITION_INDEPENDENT_CODE ON)
