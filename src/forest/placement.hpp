#pragma once
// Trees on a terrain: instances of a few tree prototypes, placed by dart throwing with a
// minimum spacing (a Poisson-disk pattern), within altitude and slope limits, deterministic
// from a seed.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "forest/limits.hpp"

namespace conifer::forest {

// What placement needs of a terrain: a square of side `extentWorld` centred at the origin
// (x, z in [−extent/2, extent/2]), its height and its normal (need not be unit).
struct TerrainQuery {
    double extentWorld = 0;
    std::function<float(float x, float z)> height;
    std::function<glm::vec3(float x, float z)> normal;
};

// One tree in the landscape; small, since the renderer uploads one per tree (36 bytes).
struct TreeInstance {
    glm::vec3 position{0.0f};  // world, metres: the foot of the trunk, on the terrain
    float rotationY = 0;       // radians about +Y
    float scale = 1;           // uniform
    std::uint32_t prototype = 0; // index into the scene's tree prototypes
    glm::vec3 tint{1.0f};      // multiplies the needle and bark colours

    bool operator==(const TreeInstance&) const = default;
};
static_assert(sizeof(TreeInstance) == 36, "TreeInstance is uploaded as is: keep it packed");

struct ForestSpec {
    std::string where = "forest"; // key path prefix for errors, e.g. "scene.json: forest"
    // How many random trees: either `count` or `densityPerKm2` (trees per km² of the whole
    // extent, rounded to the nearest whole tree), not both; both 0 = none.
    std::int64_t count = 0;
    double densityPerKm2 = 0;
    double minSpacingWorld = 0; // no two trunks (random or explicit) closer than this
    double minAltitudeWorld = -1e30;
    double maxAltitudeWorld = 1e30;
    double maxSlopeDeg = 90; // angle between the terrain normal and +Y
    double minScale = 1, maxScale = 1;
    bool randomRotation = true; // rotationY uniform in [0, 2π), else 0
    // Each tint channel is 1 + colourVariation·(2u − 1), u uniform per channel: 0 = no tint.
    double colourVariation = 0;
    // Relative weights of the prototypes (index = prototype); empty = prototype 0 only.
    std::vector<double> prototypeWeights;
    // Trees placed as given (single-tree scenes, hand-placed trees), before the random ones;
    // their y is set to the terrain height, altitude and slope limits do not apply to them.
    std::vector<TreeInstance> explicitInstances;
    // Dart-throwing budget: at most count × attemptsPerTree candidates are tried.
    int attemptsPerTree = 30;
};

struct PlacementReport {
    std::int64_t requested = 0; // random trees asked for (count, or from the density)
    std::int64_t placed = 0;    // random trees placed
    std::int64_t explicitPlaced = 0;
    std::int64_t attempts = 0;  // candidates tried
    std::int64_t rejectedSpacing = 0, rejectedAltitude = 0, rejectedSlope = 0;
    std::string message; // empty when all were placed, else why not (for the user)
};

// Places the explicit instances, then up to the requested number of random trees: uniform
// candidates (x, z), rejected when closer than minSpacingWorld to a placed tree or outside the
// altitude or slope limits, until the count is reached or the budget of attempts is spent —
// then as many as fit are returned and `report` says so; it never loops without bound.
// Deterministic: the same spec, terrain and seed give the same instances on every machine
// (conifer::Rng; positions from one stream, each tree's attributes from mixSeed(seed, index)).
// Throws InputError (keys under spec.where) for bad ranges, both count and density, an
// explicit instance outside the extent, an unknown prototype index, or more trees than
// limits.maxTrees, checked before any work.
std::vector<TreeInstance> placeForest(const ForestSpec& spec, const TerrainQuery& terrain,
                                      std::uint64_t seed, PlacementReport* report = nullptr,
                                      const ForestLimits& limits = {});

// Random trees that `spec` asks for on a terrain of side extentWorld (count or density).
std::int64_t requestedTreeCount(const ForestSpec& spec, double extentWorld);

} // namespace conifer::forest
