add_library(conifer_image STATIC image_file.cpp image_diff.cpp)
target_include_directories(conifer_image PUBLIC "${CMAKE_SOURCE_DIR}/src")
target_link_libraries(conifer_image PUBLIC conifer_core conifer_warnings PRIVATE OpenImageIO::OpenImageIO)
