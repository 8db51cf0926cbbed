add_executable(test_gl test_context.cpp test_shader_library.cpp test_gpu_evaluator.cpp)
target_link_libraries(test_gl PRIVATE conifer_gl conifer_platform GTest::gtest_main)
target_compile_definitions(test_gl PRIVATE
    CONIFER_TEST_FIXTURES="${CMAKE_CURRENT_SOURCE_DIR}/fixtures")
if(CONIFER_WITH_OSMESA)
    target_compile_definitions(test_gl PRIVATE CONIFER_HAVE_OSMESA=1)
endif()
gtest_discover_tests(test_gl NO_PRETTY_VALUES DISCOVERY_TIMEOUT 60)
