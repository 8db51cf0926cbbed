# `conifer bench`: scenarios x policies, frame timing, error against cached supersampled
# level-0 references, results (JSON, CSV, Markdown) and plots drawn into images.
# suite/summary/results/plot need no GL (tests/bench runs them anywhere); runner needs a context.
add_library(conifer_bench STATIC frame_statistics.cpp suite.cpp reference_cache.cpp results.cpp
            plot.cpp report_plots.cpp runner.cpp)
target_include_directories(conifer_bench PUBLIC "${CMAKE_SOURCE_DIR}/src")
target_link_libraries(conifer_bench PUBLIC conifer_core conifer_render conifer_image conifer_scene
                      conifer_viewer conifer_platform nlohmann_json::nlohmann_json conifer_warnings)
