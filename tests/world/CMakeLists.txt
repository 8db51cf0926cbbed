# CPU only: a World from scene files (no GL).
add_executable(test_world test_world.cpp)
target_link_libraries(test_world PRIVATE conifer_world GTest::gtest_main conifer_warnings)
target_compile_definitions(test_world PRIVATE CONIFER_TEST_SCENES="${CMAKE_SOURCE_DIR}/assets/scenes")
gtest_discover_tests(test_world NO_PRETTY_VALUES TEST_PREFIX "world." DISCOVERY_TIMEOUT 60)
