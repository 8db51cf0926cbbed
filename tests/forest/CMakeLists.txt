# CPU-only tests of conifer_forest: needle cones, twigs, the turtle, §5.1 counts, placement.
set(forest_tests
    test_needle_cone.cpp
    test_twig.cpp
    test_tree.cpp
    test_counts.cpp
    test_placement.cpp)
# The pine grammars of assets/grammars need the L-system engine (the library itself uses only
# lsystem/module.hpp).
if(TARGET conifer_lsystem)
    list(APPEND forest_tests test_grammars.cpp test_species.cpp)
endif()
add_executable(test_forest ${forest_tests})
target_link_libraries(test_forest PRIVATE conifer_forest GTest::gtest_main conifer_warnings)
if(TARGET conifer_lsystem)
    target_link_libraries(test_forest PRIVATE conifer_lsystem)
    target_compile_definitions(test_forest PRIVATE
        CONIFER_TEST_GRAMMAR_DIR="${CONIFER_ASSETS_SOURCE_DIR}/grammars")
endif()
gtest_discover_tests(test_forest NO_PRETTY_VALUES TEST_PREFIX "forest." DISCOVERY_TIMEOUT 60)
