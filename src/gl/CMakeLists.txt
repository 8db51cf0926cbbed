add_library(conifer_gl STATIC shader_library.cpp gpu_evaluator.cpp)
target_include_directories(conifer_gl PUBLIC "${CMAKE_SOURCE_DIR}/src")
target_link_libraries(conifer_gl PUBLIC conifer_core glad glm::glm conifer_warnings)
target_compile_definitions(conifer_gl PRIVATE CONIFER_GLSL_SOURCE_DIR="${CONIFER_GLSL_SOURCE_DIR}")
