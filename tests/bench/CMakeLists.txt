# bench.*: the bench's GL-free parts (BenchCpu: percentiles against brute force, the Pareto
# front against a quadratic scan, reference keys, the cache round trip through EXR, results
# writers, the tree mask, tree errors and flicker against their definitions, null reasons,
# the fly-through's frame sequences; BenchPlots: the matplotlib step on a results.csv, and
# its failure without matplotlib), the smoke run of `conifer bench --quick` through the
# real binary into a temporary folder (bench.quick_smoke: results complete and finite; never
# its speed), and bad options through the binary (bench.bad_options: exit 2, the option named).
add_executable(test_bench test_bench.cpp)
target_link_libraries(test_bench PRIVATE conifer_bench conifer_scene conifer_image GTest::gtest_main
                      conifer_warnings)
target_compile_definitions(test_bench PRIVATE CONIFER_TEST_ASSETS="${CMAKE_SOURCE_DIR}/assets")
gtest_discover_tests(test_bench NO_PRETTY_VALUES TEST_PREFIX "bench." DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120)

# Needs a GL context: the runner's level-0 budget on a tiny scene (bench.BenchLevel0SkipGl).
add_executable(test_bench_level0_skip test_level0_skip.cpp)
target_link_libraries(test_bench_level0_skip PRIVATE conifer_bench conifer_world GTest::gtest_main conifer_warnings)
target_compile_definitions(test_bench_level0_skip PRIVATE CONIFER_TEST_ASSETS="${CMAKE_SOURCE_DIR}/assets")
gtest_discover_tests(test_bench_level0_skip NO_PRETTY_VALUES TEST_PREFIX "bench." DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120)

if(TARGET conifer)
    add_test(NAME bench.quick_smoke
             COMMAND ${CMAKE_COMMAND} -DCONIFER=$<TARGET_FILE:conifer>
                     -DOUT=${CMAKE_CURRENT_BINARY_DIR}/quick_smoke
                     -P ${CMAKE_CURRENT_SOURCE_DIR}/quick_smoke.cmake)
    set_tests_properties(bench.quick_smoke PROPERTIES TIMEOUT 600)
    add_test(NAME bench.bad_options
             COMMAND ${CMAKE_COMMAND} -DCONIFER=$<TARGET_FILE:conifer> -P ${CMAKE_CURRENT_SOURCE_DIR}/bad_options.cmake)
    set_tests_properties(bench.bad_options PROPERTIES TIMEOUT 120)
endif()

# Needs a GL context: the model error (level 0 is its own reference) and a level-2 reference
# (bench.BenchModelErrorGl).
add_executable(test_bench_model_error test_model_error.cpp)
target_link_libraries(test_bench_model_error PRIVATE conifer_bench conifer_world GTest::gtest_main conifer_warnings)
target_compile_definitions(test_bench_model_error PRIVATE CONIFER_TEST_ASSETS="${CMAKE_SOURCE_DIR}/assets")
gtest_discover_tests(test_bench_model_error NO_PRETTY_VALUES TEST_PREFIX "bench." DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
