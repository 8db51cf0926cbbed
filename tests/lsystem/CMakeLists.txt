# CPU only: the L-system parser, expressions, derivation limits and the two pines.
add_executable(test_lsystem test_abop.cpp test_expression.cpp test_errors.cpp test_limits.cpp
                            test_pines.cpp)
target_link_libraries(test_lsystem PRIVATE conifer_lsystem GTest::gtest_main conifer_warnings)
target_compile_definitions(test_lsystem PRIVATE CONIFER_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
gtest_discover_tests(test_lsystem NO_PRETTY_VALUES TEST_PREFIX "lsystem." DISCOVERY_TIMEOUT 60)
