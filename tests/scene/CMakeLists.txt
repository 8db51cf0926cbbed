add_executable(test_scene test_scene.cpp)
target_link_libraries(test_scene PRIVATE conifer_scene GTest::gtest_main)
gtest_discover_tests(test_scene NO_PRETTY_VALUES DISCOVERY_TIMEOUT 60)
