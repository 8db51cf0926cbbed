# Levels of detail (issue "level-of-detail forest rendering", docs/lod.md): one tree at each
# of levels 1-3 (same view as trees_single_simple_pine, smaller), and two §5.2 forests at
# auto. Default thresholds (2/255 linear, 0.1 % of pixels): EGL and OSMesa are both llvmpipe.
foreach(level 1 2 3)
    conifer_add_golden(NAME lod_single_simple_pine_level${level} SCENE assets/scenes/single_simple_pine.json
                       ARGS "--size 160x120 --spp 4 --level ${level}")
endforeach()
conifer_add_golden(NAME lod_paper_5_2_36_auto SCENE assets/scenes/paper_5_2_36_trees.json
                   ARGS "--size 240x135 --spp 1 --level auto")
conifer_add_golden(NAME lod_paper_5_2_204_auto SCENE assets/scenes/paper_5_2_204_trees.json
                   ARGS "--size 240x135 --spp 1 --level auto")
