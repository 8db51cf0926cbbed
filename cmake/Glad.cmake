# Generate a GL 4.5 core loader with glad2 at configure time, from the specification
# shipped with python3-glad (--reproducible: no network).
find_program(GLAD_EXECUTABLE glad REQUIRED)
set(GLAD_OUT "${CMAKE_BINARY_DIR}/glad")
set(GLAD_EXTENSIONS "GL_KHR_debug,GL_ARB_pipeline_statistics_query,GL_ARB_timer_query")
if(NOT EXISTS "${GLAD_OUT}/src/gl.c")
    execute_process(
        COMMAND "${GLAD_EXECUTABLE}" --api gl:core=4.5 --extensions ${GLAD_EXTENSIONS}
                --out-path "${GLAD_OUT}" --quiet --reproducible c
        RESULT_VARIABLE glad_result OUTPUT_QUIET ERROR_VARIABLE glad_error)
    if(NOT glad_result EQUAL 0)
        message(FATAL_ERROR "glad failed to generate the GL loader: ${glad_error}")
    endif()
endif()
add_library(glad STATIC "${GLAD_OUT}/src/gl.c")
target_include_directories(glad SYSTEM PUBLIC "${GLAD_OUT}/include")
set_target_properties(glad PROPERTIES POSITION_INDEPENDENT_CODE ON)
