# Golden-image tests: conifer_add_golden(NAME SCENE <path> [ARGS "..."] [FAIL f]
# [FAIL_PERCENT p] [HARD_FAIL h] [REASON "why these thresholds"]) renders the scene through
# every headless backend built here and compares it with tests/golden/<NAME>.png.
# Defaults: a pixel fails over 2/255 in linear value, at most 0.1 % of pixels may fail,
# none over 0.25. EGL and OSMesa both use llvmpipe here, so they must agree with one golden.
set(CONIFER_GOLDEN_OUT "${CMAKE_BINARY_DIR}/golden-out")
file(MAKE_DIRECTORY "${CONIFER_GOLDEN_OUT}")
set(CONIFER_GOLDEN_BACKENDS egl)
if(CONIFER_WITH_OSMESA)
    list(APPEND CONIFER_GOLDEN_BACKENDS osmesa)
endif()

function(conifer_add_golden)
    cmake_parse_arguments(G "" "NAME;SCENE;ARGS;FAIL;FAIL_PERCENT;HARD_FAIL;REASON" "" ${ARGN})
    foreach(d FAIL:0.0078 FAIL_PERCENT:0.1 HARD_FAIL:0.25)
        string(REPLACE ":" ";" kv ${d})
        list(GET kv 0 k)
        list(GET kv 1 v)
        if(NOT DEFINED G_${k})
            set(G_${k} ${v})
        endif()
    endforeach()
    foreach(backend ${CONIFER_GOLDEN_BACKENDS})
        add_test(NAME golden.${G_NAME}.${backend}
                 COMMAND ${CMAKE_COMMAND}
                     -DCONIFER=$<TARGET_FILE:conifer>
                     -DSCENE=${CMAKE_SOURCE_DIR}/${G_SCENE}
                     -DARGS=${G_ARGS}
                     -DBACKEND=${backend}
                     -DACTUAL=${CONIFER_GOLDEN_OUT}/${G_NAME}.${backend}.png
                     -DGOLDEN=${CMAKE_CURRENT_SOURCE_DIR}/${G_NAME}.png
                     -DDIFF=${CONIFER_GOLDEN_OUT}/${G_NAME}.${backend}.diff.png
                     -DFAIL=${G_FAIL} -DFAIL_PERCENT=${G_FAIL_PERCENT} -DHARD_FAIL=${G_HARD_FAIL}
                     -P ${CMAKE_SOURCE_DIR}/cmake/GoldenTest.cmake)
        set_tests_properties(golden.${G_NAME}.${backend} PROPERTIES LABELS golden TIMEOUT 300)
    endforeach()
endfunction()

# The terrain from two cameras (issue: platform).
conifer_add_golden(NAME terrain_mountains SCENE assets/scenes/terrain_mountains.json ARGS "--size 320x180")
conifer_add_golden(NAME terrain_paper_relief SCENE assets/scenes/paper_relief_1024.json
                   ARGS "--size 320x180 --eye 160,120,160 --target 0,20,0 --fov 50")

# Every tests/golden/*.cmake adds goldens of its own part (trees, levels).
file(GLOB golden_parts "${CMAKE_CURRENT_SOURCE_DIR}/*.cmake")
foreach(part ${golden_parts})
    include(${part})
endforeach()
