# conifer_forest: tree data without GL. Needle cones and twigs (seed §4.2), the turtle that
# turns an L-system ModuleString into a TreeModel, the counts of seed §5.1, and the
# placement of tree instances on a terrain.
add_library(conifer_forest STATIC
    needle_cone.cpp
    twig.cpp
    tree.cpp
    counts.cpp
    placement.cpp
    twig_light_table.cpp)
target_include_directories(conifer_forest PUBLIC "${CMAKE_SOURCE_DIR}/src")
# Only the header src/lsystem/module.hpp is used (Module, ModuleString): no link to conifer_lsystem.
find_package(Threads REQUIRED) # twig_light_table: the ray cast over the hardware threads
target_link_libraries(conifer_forest PUBLIC conifer_core glm::glm PRIVATE conifer_warnings Threads::Threads)
