# Fuzz targets of the parsers (see docs/robustness.md).
#  - conifer_fuzz_targets: the entry functions, one per target (fuzz_targets.hpp).
#  - test_fuzz_regressions (normal build): replays corpus/ and regressions/ through them.
#  - fuzz_<target> (only with -DCONIFER_FUZZ=ON, clang): the libFuzzer executables.
add_library(conifer_fuzz_targets STATIC fuzz_targets.cpp)
target_include_directories(conifer_fuzz_targets PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(conifer_fuzz_targets PUBLIC conifer_scene conifer_lsystem conifer_forest
                      PRIVATE conifer_warnings)

if(TARGET GTest::gtest_main)
    include(GoogleTest)
    add_executable(test_fuzz_regressions test_fuzz_regressions.cpp test_fuzz_findings.cpp)
    target_link_libraries(test_fuzz_regressions PRIVATE conifer_fuzz_targets GTest::gtest_main
                          conifer_warnings)
    target_compile_definitions(test_fuzz_regressions PRIVATE
        CONIFER_FUZZ_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
    gtest_discover_tests(test_fuzz_regressions NO_PRETTY_VALUES TEST_PREFIX "fuzz." DISCOVERY_TIMEOUT 60)
endif()

if(CONIFER_FUZZ)
    set(conifer_fuzz_entries
        scene:sceneOneInput grammar:grammarOneInput derive:deriveOneInput
        module_string:moduleStringOneInput turtle:turtleOneInput)
    foreach(pair ${conifer_fuzz_entries})
        string(REPLACE ":" ";" pair "${pair}")
        list(GET pair 0 name)
        list(GET pair 1 entry)
        add_executable(fuzz_${name} fuzz_main.cpp)
        target_compile_definitions(fuzz_${name} PRIVATE CONIFER_FUZZ_ENTRY=${entry})
        target_link_libraries(fuzz_${name} PRIVATE conifer_fuzz_targets conifer_warnings)
        target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
    endforeach()
endif()
