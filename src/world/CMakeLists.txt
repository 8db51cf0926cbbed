# conifer_world: a scene made concrete, without GL. The terrain, each tree prototype grown
# once (grammar with the scene's #define overrides -> derivation -> turtle -> TreeModel), and
# the forest's instances placed on the terrain, with the counts of seed §5.1.
add_library(conifer_world STATIC world.cpp)
target_include_directories(conifer_world PUBLIC "${CMAKE_SOURCE_DIR}/src")
target_link_libraries(conifer_world PUBLIC conifer_core conifer_scene conifer_terrain conifer_lsystem
                      conifer_forest glm::glm PRIVATE conifer_warnings)
