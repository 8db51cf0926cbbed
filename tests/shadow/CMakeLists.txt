# shadow.*: sun shadows and aerial perspective through a headless context (ShadowGl).
add_executable(test_shadow test_shadow.cpp)
target_include_directories(test_shadow PRIVATE "${CMAKE_SOURCE_DIR}/tests")
target_link_libraries(test_shadow PRIVATE conifer_render conifer_world conifer_platform conifer_image
                      GTest::gtest_main conifer_warnings)
gtest_discover_tests(test_shadow NO_PRETTY_VALUES TEST_PREFIX "shadow." DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)

# sky.*: sky occlusion through the crowns (SkyOcclusionGl), its scene key.
add_executable(test_sky_occlusion test_sky_occlusion.cpp)
target_include_directories(test_sky_occlusion PRIVATE "${CMAKE_SOURCE_DIR}/tests")
target_link_libraries(test_sky_occlusion PRIVATE conifer_render conifer_world conifer_platform conifer_image
                      GTest::gtest_main conifer_warnings)
gtest_discover_tests(test_sky_occlusion NO_PRETTY_VALUES TEST_PREFIX "sky." DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
