cmake_minimum_required(VERSION 3.19)
# `conifer bench` on bad options: exit code 2 and a message naming the option, before any
# GL work (each case must fail fast, so the whole test takes well under a second per case).
# "options|expected text": options are split like a shell command line.
set(cases
    "--only 5.3|--only: unknown scenario or group '5.3'"
    "--size 0x5|--size"
    "--frames -3|--frames: must be in 1..100000"
    "--warmup -2|--warmup: must be in 0..10000"
    "--ref-spp 5000|--ref-spp: must be in 1..4096"
    "--flythrough-samples 0|--flythrough-samples: must be in 1..1000"
    "--flicker-frames 0|--flicker-frames: must be in 1..120"
    "--max-level0-seconds -5|--max-level0-seconds: must be in 0..1e7 seconds"
    "--backend vulkan --quick|--backend: unknown backend 'vulkan'"
    "--quick --out /proc/conifer-no-such/x|cannot create the output folder")
foreach(c ${cases})
    string(FIND "${c}" "|" bar)
    string(SUBSTRING "${c}" 0 ${bar} options)
    math(EXPR after "${bar} + 1")
    string(SUBSTRING "${c}" ${after} -1 expected)
    separate_arguments(parts UNIX_COMMAND "${options}")
    execute_process(COMMAND "${CONIFER}" bench ${parts} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err TIMEOUT 60)
    if(NOT rc EQUAL 2)
        message(FATAL_ERROR "conifer bench ${parts}: exit ${rc}, expected 2\n${err}")
    endif()
    string(FIND "${err}" "${expected}" at)
    if(at EQUAL -1)
        message(FATAL_ERROR "conifer bench ${parts}: stderr lacks '${expected}':\n${err}")
    endif()
endforeach()
