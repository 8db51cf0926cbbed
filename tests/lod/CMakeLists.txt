# lod.*: level choice and culling on the CPU (LodCpu), and the LOD passes through a headless GL
# context (LodGl): each level against the supersampled level-0 reference, transitions,
# ordering, culling, NaN scan.
add_executable(test_lod test_lod.cpp)
target_link_libraries(test_lod PRIVATE conifer_render conifer_world conifer_platform conifer_image
                      GTest::gtest_main conifer_warnings)
target_compile_definitions(test_lod PRIVATE CONIFER_TEST_SCENES="${CMAKE_SOURCE_DIR}/assets/scenes")
gtest_discover_tests(test_lod TEST_PREFIX "lod." DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
