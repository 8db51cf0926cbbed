# Runs one golden-image test (invoked by ctest through `cmake -P`):
#   render SCENE with ARGS through BACKEND to ACTUAL, then `conifer diff` it against GOLDEN
#   under the thresholds, leaving the heat map at DIFF. With UPDATE=1 the actual image
#   replaces the golden (`make update-golden`); a missing golden fails.
foreach(var CONIFER SCENE BACKEND ACTUAL GOLDEN DIFF FAIL FAIL_PERCENT HARD_FAIL)
    if(NOT DEFINED ${var})
        message(FATAL_ERROR "GoldenTest.cmake: ${var} not set")
    endif()
endforeach()
separate_arguments(render_args UNIX_COMMAND "${ARGS}")
execute_process(COMMAND "${CONIFER}" render "${SCENE}" -o "${ACTUAL}" --backend "${BACKEND}" ${render_args}
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
    message(FATAL_ERROR "render failed (exit ${rc}):\n${out}${err}")
endif()
if("$ENV{CONIFER_UPDATE_GOLDEN}" STREQUAL "1")
    # The EGL render is the golden; the other backends must then agree with it.
    if(BACKEND STREQUAL "egl")
        file(COPY_FILE "${ACTUAL}" "${GOLDEN}")
        message(STATUS "updated golden ${GOLDEN}")
    endif()
    return()
endif()
if(NOT EXISTS "${GOLDEN}")
    message(FATAL_ERROR "missing golden image ${GOLDEN}\n  actual image: ${ACTUAL}\n"
                        "  look at it, then run `make update-golden` to accept it")
endif()
execute_process(COMMAND "${CONIFER}" diff "${ACTUAL}" "${GOLDEN}" -o "${DIFF}" --fail "${FAIL}"
                        --fail-percent "${FAIL_PERCENT}" --hard-fail "${HARD_FAIL}"
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
    message(FATAL_ERROR "golden mismatch (exit ${rc}):\n${out}${err}\n  actual: ${ACTUAL}\n  golden: ${GOLDEN}\n  heat map: ${DIFF}")
endif()
message(STATUS "${out}")
