# The L-system engine: grammar parser, expressions, bounded derivation. No GL.
add_library(conifer_lsystem STATIC expression.cpp grammar.cpp derive.cpp)
target_include_directories(conifer_lsystem PUBLIC "${CMAKE_SOURCE_DIR}/src")
target_link_libraries(conifer_lsystem PUBLIC conifer_core PRIVATE conifer_warnings)
