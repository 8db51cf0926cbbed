# Sun shadows, sky occlusion and aerial perspective (issue #15, README, Shadows): one pine with
# its shadow at level 0 (the explicit needles cast it) and at levels 2, 3 and 4 (level 4 casts
# through its volume), and the 204-tree stand at auto; both scenes have lights.sky.occlusion.
# Default thresholds (2/255 linear, 0.1 % of pixels): EGL and OSMesa are both llvmpipe.
foreach(level 0 2 3 4)
    conifer_add_golden(NAME shadows_single_simple_pine_level${level} SCENE assets/scenes/single_simple_pine_shadows.json
                       ARGS "--size 160x120 --spp 4 --level ${level}")
endforeach()
conifer_add_golden(NAME shadows_paper_5_2_204_auto SCENE assets/scenes/paper_5_2_204_trees_shadows.json
                   ARGS "--size 240x135 --spp 1 --level auto")
