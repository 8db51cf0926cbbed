#pragma once
// The scene of the LOD tests: one kind of pine (the shipped single_simple_pine parameters)
// on flat ground under the default lights; `trees` is the JSON list of explicit trees.
#include <string>

#include <glm/trigonometric.hpp>

#include "forest/needle_cone.hpp"

inline std::string lodPineScene(const std::string& trees) {
    return R"({ "seed": 11,
      "terrain": { "mountains": 1, "subdivisions": 2, "extent": 4000, "height": 0 },
      "lights": { "suns": [ { "direction": [0.5, 0.7, 0.6], "color": [1.0, 0.95, 0.88], "intensity": 2.8 } ],
                  "sky": { "color": [0.55, 0.68, 0.9], "intensity": 0.5 } },
      "prototypes": [ { "name": "simple_pine", "grammar": "simple_pine.lsys", "defines": { "BRANCHES": 16, "CONES": 40 },
          "needles": { "per_cone": 16, "length": 0.35, "radius": 0.0035, "angle": 45 },
          "needle_material": { "diffuse": [0.10, 0.24, 0.06], "specular": [0.06, 0.06, 0.05], "shininess": 24 } } ],
      "forest": { "trees": [ )" + trees + R"( ] } })";
}

// The needles of that pine (l 0.35 m, r 3.5 mm, 45 deg), `needlesPerCone` to a cone.
inline conifer::forest::NeedleParams lodPineNeedles(int needlesPerCone) {
    conifer::forest::NeedleParams p;
    p.needlesPerCone = needlesPerCone;
    p.needleLengthWorld = 0.35;
    p.needleRadiusWorld = 0.0035;
    p.needleAngleRad = glm::radians(45.0);
    return p;
}
