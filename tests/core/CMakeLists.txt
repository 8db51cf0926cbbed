add_executable(test_core test_rng.cpp)
target_link_libraries(test_core PRIVATE conifer_core GTest::gtest_main)
gtest_discover_tests(test_core NO_PRETTY_VALUES DISCOVERY_TIMEOUT 60)
