# The level-of-detail tests, one executable each, all linked alike; TIMEOUT in seconds.
function(conifer_lod_test name timeout)
    add_executable(${name} ${name}.cpp)
    target_include_directories(${name} PRIVATE "${CMAKE_SOURCE_DIR}/tests")
    target_link_libraries(${name} PRIVATE conifer_render conifer_world conifer_platform conifer_image
                          GTest::gtest_main conifer_warnings)
    target_compile_definitions(${name} PRIVATE CONIFER_TEST_SCENES="${CMAKE_SOURCE_DIR}/assets/scenes")
    gtest_discover_tests(${name} NO_PRETTY_VALUES TEST_PREFIX "lod." DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT ${timeout})
endfunction()

# lod.*: level choice and culling on the CPU (LodCpu), and the LOD passes through a headless GL
# context (LodGl): each level against the supersampled level-0 reference, transitions,
# ordering, culling, NaN scan.
conifer_lod_test(test_lod 300)
# Isolated needle, cone and twig at each level against level 0: coverage and radiance apart.
conifer_lod_test(test_lod_isolated 300)
# The same on the species' needles (Scots pine, Norway spruce; docs/species.md): 20-90 s a
# test on llvmpipe with the machine loaded (level 0 rendered 128 times finer).
conifer_lod_test(test_lod_isolated_species 600)
# Where the whole tree's error comes from: coverage and radiance apart, level k vs level 0, for
# the whole tree of both pines (CONIFER_LOD_DECOMPOSE=1: one twig, one whorl, the needles, the
# wood too).
conifer_lod_test(test_lod_tree_error 600)
# Twig-cluster culling: clusters bound their items; culling never changes the image.
conifer_lod_test(test_lod_culling 300)
# Level 2's resolved cones (larger than a few pixels) against the explicit needles.
conifer_lod_test(test_lod_cone_resolved 300)
# Where lim1 belongs: levels 1 and 2 against level 0 over needle footprints, and the default
# limits' choice against those errors.
conifer_lod_test(test_lod_limits 300)
# Level 4, the whole tree: its tables, the tree at lim3 against levels 3 and 0 for every
# prototype of the list, the jump at lim3, sub-pixel trees keeping their coverage.
conifer_lod_test(test_lod_tree 300)
# The GPU-driven level frames against the CPU path: the same trees per level, the same image.
conifer_lod_test(test_gpu_lod 300)
# Level 4's crowns through a tree layer at a fraction of the frame's resolution: main's layer at
# 1, the tree signal at 1/2 and 1/4, no crown over a near ridge.
conifer_lod_test(test_tree_layer_resolution 300)
# Level 4's tables cached on disk and shared in memory: read back bit for bit, bad files
# recomputed, the key, one computation per process, the same image from the cache.
conifer_lod_test(test_lod_tree_cache 300)
# Lone trees at low resolution (the species at 320x180): each level's tree signal against
# level 0 at 8 spp, the wood thinner than a pixel at its true coverage (a mature tree's level 0
# at 8 spp: 2-5 min a species on llvmpipe, loaded).
conifer_lod_test(test_lod_wood 900)
# The CPU path's level choice per tree from its own prototype's limits (resolved once per
# prototype a frame).
conifer_lod_test(test_lod_choice 300)
# The GPU-driven frame's radix sort (render::DrawKeySort) against std::sort of the same keys.
conifer_lod_test(test_draw_key_sort 300)
# Level 4's march matched to the pixel footprint: the density's mips keep the mass, the full
# march bit for bit where a pixel is below two cells, its tree signal and colour elsewhere.
conifer_lod_test(test_footprint_march 300)
# Level 4's sub-pixel trees splatted: the coverage of their sorted one-pixel squares, the light
# per covered area within a bound, both paths alike, no proxy rasterised, none behind the terrain.
conifer_lod_test(test_tree_splat 300)
