# test_twig: the twig (level 3) shader against explicit needles (ray cast), against level 2,
# and for numerical safety. CPU tests (*Cpu*) check the ray caster itself; GL tests (*Gl*) run
# glsl/lib/twig.glsl through the GPU evaluator.
add_library(conifer_twig_truth STATIC explicit_twig.cpp)
target_include_directories(conifer_twig_truth PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/.."
                                                     "${CMAKE_SOURCE_DIR}/src")
target_link_libraries(conifer_twig_truth PUBLIC conifer_core conifer_warnings glm::glm)

set(twig_test_sources test_twig_cpu.cpp)
set(twig_with_gl OFF)
if(EXISTS "${CMAKE_SOURCE_DIR}/src/gl/gpu_evaluator.hpp" AND TARGET conifer_gl
   AND TARGET conifer_platform AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/test_twig_gl.cpp")
    set(twig_with_gl ON)
    list(APPEND twig_test_sources test_twig_gl.cpp test_twig_table_gl.cpp)
endif()
add_executable(test_twig ${twig_test_sources})
target_link_libraries(test_twig PRIVATE conifer_twig_truth GTest::gtest_main)
if(twig_with_gl)
    target_link_libraries(test_twig PRIVATE conifer_gl conifer_platform conifer_forest)
endif()
gtest_discover_tests(test_twig NO_PRETTY_VALUES TEST_PREFIX "twig." DISCOVERY_TIMEOUT 60)
