add_executable(conifer main.cpp)
target_link_libraries(conifer PRIVATE conifer_core CLI11::CLI11 conifer_warnings)
