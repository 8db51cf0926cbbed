add_executable(test_shading test_shading.cpp)
target_link_libraries(test_shading PRIVATE conifer_gl conifer_platform conifer_core GTest::gtest_main)
gtest_discover_tests(test_shading NO_PRETTY_VALUES DISCOVERY_TIMEOUT 60)

find_package(benchmark QUIET)
if(benchmark_FOUND)
    add_executable(bench_shading bench_shading.cpp)
    target_link_libraries(bench_shading PRIVATE conifer_gl conifer_platform conifer_core benchmark::benchmark)
endif()

# Level 2 against explicit needles: ray casting through capped cylinders on a cone (probe).
add_executable(test_cone_explicit test_cone_explicit.cpp)
target_include_directories(test_cone_explicit PRIVATE "${CMAKE_SOURCE_DIR}/tests")
target_link_libraries(test_cone_explicit PRIVATE conifer_gl conifer_platform conifer_core GTest::gtest_main)
gtest_discover_tests(test_cone_explicit NO_PRETTY_VALUES DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)
