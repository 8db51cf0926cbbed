add_library(conifer_core STATIC error.cpp rng.cpp data_dir.cpp atomic_file.cpp)
target_include_directories(conifer_core PUBLIC "${CMAKE_SOURCE_DIR}/src")
target_link_libraries(conifer_core PUBLIC conifer_warnings)
