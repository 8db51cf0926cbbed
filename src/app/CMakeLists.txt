add_executable(conifer main.cpp cli_util.cpp cmd_info.cpp cmd_render.cpp cmd_diff.cpp cmd_view.cpp cmd_lsystem.cpp cmd_probe.cpp
               cmd_bench.cpp render_path.cpp)
target_link_libraries(conifer PRIVATE conifer_core conifer_render conifer_platform conifer_image
                      conifer_scene conifer_lsystem conifer_viewer conifer_bench PkgConfig::IMGUI CLI11::CLI11 nlohmann_json::nlohmann_json conifer_warnings)
# `make build` leaves the executable at build/conifer.
set_target_properties(conifer PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}")
