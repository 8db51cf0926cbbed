# `conifer bench`: scenarios x policies, frame timing, errors on the tree pixels against cached
# supersampled level-0 references, flicker, results (JSON, CSV, Markdown), and plots drawn by
# bench_plots.py (matplotlib) from results.csv. suite/results/tree_metrics need no GL
# (tests/bench runs them anywhere); runner needs a context.
add_library(conifer_bench STATIC frame_statistics.cpp suite.cpp reference_cache.cpp results.cpp
            tree_metrics.cpp pareto_check.cpp report_plots.cpp runner.cpp)
target_include_directories(conifer_bench PUBLIC "${CMAKE_SOURCE_DIR}/src")
target_compile_definitions(conifer_bench PRIVATE
                           CONIFER_BENCH_PLOT_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/bench_plots.py")
target_link_libraries(conifer_bench PUBLIC conifer_core conifer_render conifer_image conifer_scene
                      conifer_viewer conifer_platform nlohmann_json::nlohmann_json conifer_warnings)
