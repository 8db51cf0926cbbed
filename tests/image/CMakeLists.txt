add_executable(test_image test_image.cpp)
target_link_libraries(test_image PRIVATE conifer_image GTest::gtest_main)
gtest_discover_tests(test_image NO_PRETTY_VALUES DISCOVERY_TIMEOUT 60)
