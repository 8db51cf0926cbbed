# Level 0 (explicit needles, issue "explicit-needle ground truth"): one tree of each grammar
# up close, and a small forest. Default thresholds (2/255 linear, 0.1 % of pixels).
conifer_add_golden(NAME trees_single_simple_pine SCENE assets/scenes/single_simple_pine.json
                   ARGS "--size 320x240 --spp 4 --level 0")
conifer_add_golden(NAME trees_single_complex_pine SCENE assets/scenes/single_complex_pine.json
                   ARGS "--size 320x240 --spp 4 --level 0")
conifer_add_golden(NAME trees_small_forest SCENE assets/scenes/small_forest.json
                   ARGS "--size 320x240 --spp 4 --level 0")
