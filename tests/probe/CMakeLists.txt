# `conifer probe` through the real binary: values against the double-precision references of
# tests/shading/reference.hpp, the CSV round trip, and exit codes on bad input.
if(TARGET conifer)
    add_executable(test_probe test_probe.cpp)
    target_include_directories(test_probe PRIVATE "${CMAKE_SOURCE_DIR}/tests" "${CMAKE_SOURCE_DIR}/src")
    target_link_libraries(test_probe PRIVATE conifer_core glm::glm nlohmann_json::nlohmann_json GTest::gtest_main)
    target_compile_definitions(test_probe PRIVATE CONIFER_EXE="$<TARGET_FILE:conifer>")
    add_dependencies(test_probe conifer)
    gtest_discover_tests(test_probe NO_PRETTY_VALUES TEST_PREFIX "probe." DISCOVERY_TIMEOUT 60)
endif()
