# Determinism: committed hashes of a stochastic derivation and a placement (CPU), and the same
# scene rendered by two processes compared pixel for pixel (needs a GL context).
add_executable(test_determinism test_determinism.cpp)
target_link_libraries(test_determinism PRIVATE conifer_lsystem conifer_forest conifer_terrain
                      GTest::gtest_main conifer_warnings)
target_compile_definitions(test_determinism PRIVATE
    CONIFER_TEST_GRAMMAR_DIR="${CONIFER_ASSETS_SOURCE_DIR}/grammars")
gtest_discover_tests(test_determinism NO_PRETTY_VALUES TEST_PREFIX "determinism." DISCOVERY_TIMEOUT 60)

if(TARGET conifer_render)
    set(determinism_backends egl)
    if(CONIFER_WITH_OSMESA)
        list(APPEND determinism_backends osmesa)
    endif()
    foreach(backend ${determinism_backends})
        add_test(NAME determinism.two_processes_same_pixels.${backend}
                 COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_twice.sh $<TARGET_FILE:conifer>
                         ${CMAKE_SOURCE_DIR}/assets/scenes/small_forest.json ${backend})
        # 77: no such GL context on this machine (the script prints why).
        set_tests_properties(determinism.two_processes_same_pixels.${backend} PROPERTIES
            TIMEOUT 300 SKIP_RETURN_CODE 77)
    endforeach()
endif()
