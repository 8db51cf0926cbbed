# The fly-through's logic without GL: the camera controller, camera paths, frame-time history.
add_library(conifer_viewer STATIC fly_camera.cpp camera_path.cpp frame_time_history.cpp input_script.cpp
            frame_budget.cpp)
target_include_directories(conifer_viewer PUBLIC "${CMAKE_SOURCE_DIR}/src")
target_link_libraries(conifer_viewer PUBLIC conifer_core conifer_scene glm::glm
                      nlohmann_json::nlohmann_json conifer_warnings)
