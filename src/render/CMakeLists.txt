add_library(conifer_render STATIC render_target.cpp camera.cpp terrain_pass.cpp tree_pass.cpp
            frame_renderer.cpp offscreen.cpp lod.cpp crown_overlap.cpp lod_clusters.cpp lod_pass.cpp gpu_lod.cpp draw_key_sort.cpp shadow_pass.cpp table_cache.cpp lod_tree.cpp tree_volume_cache.cpp
            sky_occlusion.cpp)
target_include_directories(conifer_render PUBLIC "${CMAKE_SOURCE_DIR}/src")
target_link_libraries(conifer_render PUBLIC conifer_gl conifer_image conifer_scene conifer_terrain
                      conifer_world conifer_warnings)
