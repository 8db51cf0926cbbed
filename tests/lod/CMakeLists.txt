# lod.*: level choice and culling on the CPU (LodCpu), and the LOD passes through a headless GL
# context (LodGl): each level against the supersampled level-0 reference, transitions,
# ordering, culling, NaN scan.
add_executable(test_lod test_lod.cpp)
target_include_directories(test_lod PRIVATE "${CMAKE_SOURCE_DIR}/tests")
target_link_libraries(test_lod PRIVATE conifer_render conifer_world conifer_platform conifer_image
                      GTest::gtest_main conifer_warnings)
target_compile_definitions(test_lod PRIVATE CONIFER_TEST_SCENES="${CMAKE_SOURCE_DIR}/assets/scenes")
gtest_discover_tests(test_lod TEST_PREFIX "lod." DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)

# Isolated needle, cone and twig at each level against level 0: coverage and radiance apart.
add_executable(test_lod_isolated test_lod_isolated.cpp)
target_include_directories(test_lod_isolated PRIVATE "${CMAKE_SOURCE_DIR}/tests")
target_link_libraries(test_lod_isolated PRIVATE conifer_render conifer_world conifer_platform conifer_image
                      GTest::gtest_main conifer_warnings)
target_compile_definitions(test_lod_isolated PRIVATE CONIFER_TEST_SCENES="${CMAKE_SOURCE_DIR}/assets/scenes")
gtest_discover_tests(test_lod_isolated TEST_PREFIX "lod." DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)

# Where the whole tree's error comes from: coverage and radiance apart, level k vs level 0, for
# one twig, one whorl, the needles, the wood and the whole tree of both pines.
add_executable(test_lod_tree_error test_lod_tree_error.cpp)
target_include_directories(test_lod_tree_error PRIVATE "${CMAKE_SOURCE_DIR}/tests")
target_link_libraries(test_lod_tree_error PRIVATE conifer_render conifer_world conifer_platform conifer_image
                      GTest::gtest_main conifer_warnings)
target_compile_definitions(test_lod_tree_error PRIVATE CONIFER_TEST_SCENES="${CMAKE_SOURCE_DIR}/assets/scenes")
gtest_discover_tests(test_lod_tree_error TEST_PREFIX "lod." DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)

# Twig-cluster culling: clusters bound their items; culling never changes the image.
add_executable(test_lod_culling test_lod_culling.cpp)
target_include_directories(test_lod_culling PRIVATE "${CMAKE_SOURCE_DIR}/tests")
target_link_libraries(test_lod_culling PRIVATE conifer_render conifer_world conifer_platform conifer_image
                      GTest::gtest_main conifer_warnings)
target_compile_definitions(test_lod_culling PRIVATE CONIFER_TEST_SCENES="${CMAKE_SOURCE_DIR}/assets/scenes")
gtest_discover_tests(test_lod_culling TEST_PREFIX "lod." DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)

# Level 2's resolved cones (larger than a few pixels) against the explicit needles.
add_executable(test_lod_cone_resolved test_lod_cone_resolved.cpp)
target_include_directories(test_lod_cone_resolved PRIVATE "${CMAKE_SOURCE_DIR}/tests")
target_link_libraries(test_lod_cone_resolved PRIVATE conifer_render conifer_world conifer_platform conifer_image
                      GTest::gtest_main conifer_warnings)
target_compile_definitions(test_lod_cone_resolved PRIVATE CONIFER_TEST_SCENES="${CMAKE_SOURCE_DIR}/assets/scenes")
gtest_discover_tests(test_lod_cone_resolved TEST_PREFIX "lod." DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
