add_library(conifer_scene STATIC json_reader.cpp scene.cpp)
target_include_directories(conifer_scene PUBLIC "${CMAKE_SOURCE_DIR}/src")
target_link_libraries(conifer_scene PUBLIC conifer_core conifer_terrain glm::glm
                      nlohmann_json::nlohmann_json conifer_warnings)
target_compile_definitions(conifer_scene PRIVATE CONIFER_ASSETS_SOURCE_DIR="${CONIFER_ASSETS_SOURCE_DIR}")
