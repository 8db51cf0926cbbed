add_library(conifer_terrain STATIC fractal_terrain.cpp)
target_include_directories(conifer_terrain PUBLIC "${CMAKE_SOURCE_DIR}/src")
target_link_libraries(conifer_terrain PUBLIC conifer_core glm::glm conifer_warnings)
