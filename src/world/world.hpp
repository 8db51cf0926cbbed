#pragma once
// A scene made concrete (no GL): the fractal terrain, each tree prototype grown once, and the
// forest's instances on the terrain. The renderer draws a World; --stats reports its counts.
//
// For prototype i of the scene: the grammar is loaded with the scene's `defines` overriding
// its #define constants, derived with the scene seed (bounded by lsystem::DeriveLimits),
// and walked by the turtle with the scene's needle parameters (seed §4.2: N, l, r, φ, dh).
// The grammar's NEEDLES constant and the scene's needles.per_cone are one quantity: when the
// scene does not override NEEDLES, it is set to per_cone; when it does, the two must agree.
// A prototype with `height` > 0 has its wood and twig positions scaled so that its highest
// wood point is at that height; needle sizes stay as the scene gives them (they are physical).
#include <cstdint>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <string>
#include <vector>

#include "forest/counts.hpp"
#include "forest/limits.hpp"
#include "forest/placement.hpp"
#include "forest/tree.hpp"
#include "lsystem/derive.hpp"
#include "scene/scene.hpp"
#include "terrain/fractal_terrain.hpp"

namespace conifer::world {

struct Prototype {
    std::string name;
    forest::TreeModel model;    // tree space: metres, Y up, foot of the trunk at the origin
    forest::TreeCounts counts;  // seed §5.1 counts of one tree
    forest::PrototypeBytes bytes;
    double woodHeightWorld = 0; // highest wood point after the optional rescale
    scene::Material needle, bark;
    // The bark's colour by height (scene key "bark_upper"): bark.diffuse below tree-space
    // height barkBandTree.x, barkUpperDiffuse above barkBandTree.y, linear between; both
    // colours equal when the scene gives one. The shaders' barkDiffuseAt (glsl/lib/bark.glsl).
    glm::vec3 barkUpperDiffuse{0.0f};
    glm::vec2 barkBandTree{0.0f};
};

// The bark's diffuse colour at tree-space height yTree (the shaders' barkDiffuseAt), and its
// mean over the prototype's wood weighted by lateral area (2 pi r l per segment, integrated
// along each segment): level 4's one bark colour per prototype.
glm::vec3 barkDiffuseAt(const Prototype& p, double yTree);
glm::vec3 meanBarkDiffuse(const Prototype& p);

struct World {
    terrain::FractalTerrain terrain;
    std::vector<Prototype> prototypes;         // in the scene's order
    std::vector<forest::TreeInstance> instances; // explicit trees first, then the random ones
    forest::PlacementReport placement;
    forest::TreeCounts landscapeCounts;        // sum over instances of their prototype's counts
    std::int64_t treesRequested = 0;           // explicit trees + forest.count
};

struct WorldLimits {
    lsystem::DeriveLimits derive;
    forest::ForestLimits forest;
};

// Grows one prototype (scene.prototypes[index]). Errors: grammar errors keep their
// "file:line:col" and name the scene key; a bad #define override or per_cone/NEEDLES mismatch
// is InputError("<scene>: prototypes[i].defines.NAME", ...); turtle errors name
// "<scene>: prototypes[i] (<grammar>): module k 'X'".
Prototype buildPrototype(const scene::Scene& scene, std::size_t index, const WorldLimits& limits = {});

// The whole world. Also throws InputError("<scene>: forest.count", ...) when the requested
// trees would exceed limits.forest (checked before placement).
World buildWorld(const scene::Scene& scene, const WorldLimits& limits = {});

// Scales a tree's wood and twig positions by `factor` about its foot (needles unchanged)
// and recomputes its conservative bounds and bounding sphere.
void scaleTreeWood(forest::TreeModel& tree, double factor);

// Highest y of the wood (segment ends), metres in tree space; 0 for a tree without wood.
double woodHeightWorld(const forest::TreeModel& tree);

} // namespace conifer::world
