# CPU only: camera controller, camera paths, input scripts, frame-time statistics, frame budget.
add_executable(test_viewer test_fly_camera.cpp test_frame_budget.cpp)
target_link_libraries(test_viewer PRIVATE conifer_viewer GTest::gtest_main)
gtest_discover_tests(test_viewer NO_PRETTY_VALUES TEST_PREFIX "viewer." DISCOVERY_TIMEOUT 60)

# Needs a headless GL context (EGL or OSMesa): a camera path rendered to PNG frames through
# the capture path of `render` (src/app/render_path.cpp, compiled in here as in the app).
add_executable(test_viewer_render_path test_render_path.cpp ${CMAKE_SOURCE_DIR}/src/app/render_path.cpp)
target_link_libraries(test_viewer_render_path PRIVATE conifer_viewer conifer_render conifer_platform
                      conifer_image GTest::gtest_main conifer_warnings)
gtest_discover_tests(test_viewer_render_path NO_PRETTY_VALUES TEST_PREFIX "viewer." DISCOVERY_TIMEOUT 60)

# Needs Xvfb (fails naming the package otherwise; setup installs it): the real window against headless render.
add_test(NAME viewer.window_under_xvfb
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_view_xvfb.sh $<TARGET_FILE:conifer> ${CMAKE_SOURCE_DIR})
set_tests_properties(viewer.window_under_xvfb PROPERTIES TIMEOUT 600)
