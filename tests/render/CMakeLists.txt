# Needs a GL context (headless EGL or OSMesa): the tree passes of level 0.
add_executable(test_render test_tree_pass.cpp test_finite_renders.cpp)
target_link_libraries(test_render PRIVATE conifer_render conifer_world conifer_platform GTest::gtest_main
                      conifer_warnings)
target_compile_definitions(test_render PRIVATE CONIFER_TEST_SCENES="${CMAKE_SOURCE_DIR}/assets/scenes")
gtest_discover_tests(test_render NO_PRETTY_VALUES TEST_PREFIX "render." DISCOVERY_TIMEOUT 60)

# CPU only: the disk cache of the levels' start-up tables.
add_executable(test_table_cache test_table_cache.cpp)
target_link_libraries(test_table_cache PRIVATE conifer_render GTest::gtest_main conifer_warnings)
gtest_discover_tests(test_table_cache NO_PRETTY_VALUES TEST_PREFIX "render." DISCOVERY_TIMEOUT 60)
