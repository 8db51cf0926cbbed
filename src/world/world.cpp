#include "world/world.hpp"

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <numbers>

#include "core/error.hpp"
#include "forest/needle_cone.hpp"
#include "forest/twig.hpp"
#include "lsystem/grammar.hpp"

namespace conifer::world {

namespace {

std::string prototypeKey(const scene::Scene& scene, std::size_t index) {
    return scene.file + ": prototypes[" + std::to_string(index) + "]";
}

void growBox(forest::Bounds& b, bool& first, const glm::dvec3& p, double pad) {
    const glm::dvec3 lo = p - glm::dvec3(pad), hi = p + glm::dvec3(pad);
    if (first) {
        b.min = lo;
        b.max = hi;
        first = false;
        return;
    }
    b.min = glm::min(b.min, lo);
    b.max = glm::max(b.max, hi);
}

// Conservative bounds: each segment's ends padded by its radius, each twig's ends padded by a
// needle length (every needle starts on the twig axis and is l long).
void recomputeBounds(forest::TreeModel& tree) {
    bool first = true;
    forest::Bounds b;
    for (const forest::BranchSegment& s : tree.segments) {
        const double r = std::max(s.radiusBaseWorld, s.radiusTopWorld);
        growBox(b, first, s.base, r);
        growBox(b, first, s.top(), r);
    }
    const double l = tree.cone.params.needleLengthWorld;
    for (const forest::TwigPlacement& t : tree.twigs) {
        const double len = t.coneCount * forest::twigConeSpacingWorld(tree.cone, t);
        growBox(b, first, t.base, l);
        growBox(b, first, t.base + t.axis * len, l);
    }
    tree.bounds = b;
    tree.sphereCentre = 0.5 * (b.min + b.max);
    tree.sphereRadiusWorld = 0.5 * glm::distance(b.min, b.max);
}

} // namespace

double woodHeightWorld(const forest::TreeModel& tree) {
    double top = 0;
    for (const forest::BranchSegment& s : tree.segments) top = std::max({top, s.base.y, s.top().y});
    return top;
}

void scaleTreeWood(forest::TreeModel& tree, double factor) {
    for (forest::BranchSegment& s : tree.segments) {
        s.base *= factor;
        s.lengthWorld *= factor;
        s.radiusBaseWorld *= factor;
        s.radiusTopWorld *= factor;
    }
    for (forest::TwigPlacement& t : tree.twigs) {
        // The twig's cones keep spanning the (scaled) branch under them: their spacing scales,
        // the needles themselves do not.
        t.coneSpacingWorld = forest::twigConeSpacingWorld(tree.cone, t) * factor;
        t.base *= factor;
    }
    recomputeBounds(tree);
}

Prototype buildPrototype(const scene::Scene& scene, std::size_t index, const WorldLimits& limits) {
    const scene::TreePrototype& p = scene.prototypes.at(index);
    const std::string key = prototypeKey(scene, index);

    // NEEDLES (the grammar's needles per cone) and needles.per_cone are one quantity.
    std::map<std::string, double> defines = p.defines;
    if (auto it = defines.find("NEEDLES"); it != defines.end()) {
        if (it->second != p.needlesPerCone)
            throw InputError(key + ".defines.NEEDLES",
                             "is " + std::to_string(it->second) + " but needles.per_cone is " +
                                 std::to_string(p.needlesPerCone) +
                                 ": they are the same quantity, give equal values (or only per_cone)");
    }

    lsystem::Grammar grammar;
    try {
        // Load once with the scene's overrides; if the grammar has NEEDLES and the scene left it
        // alone, load again with NEEDLES = per_cone so that the string and the turtle agree.
        grammar = lsystem::loadGrammar(p.grammar, defines);
        if (!defines.count("NEEDLES") && grammar.constants.count("NEEDLES") &&
            grammar.constants.at("NEEDLES") != p.needlesPerCone) {
            defines["NEEDLES"] = p.needlesPerCone;
            grammar = lsystem::loadGrammar(p.grammar, defines);
        }
    } catch (const InputError& e) {
        throw InputError(e.where(), e.reason() + " (grammar of " + key + ")");
    }

    lsystem::ModuleString modules;
    try {
        const std::uint64_t seed = p.seed >= 0 ? static_cast<std::uint64_t>(p.seed) : scene.seed;
        modules = lsystem::derive(grammar, p.steps, seed, limits.derive);
    } catch (const InputError& e) {
        throw InputError(e.where(), e.reason() + " (deriving " + key + ")");
    }

    forest::TurtleParams turtle;
    turtle.sourceName = key + " (" + p.grammar.filename().string() + ")";
    turtle.needles.needlesPerCone = p.needlesPerCone;
    turtle.needles.needleLengthWorld = p.needleLengthWorld;
    turtle.needles.needleRadiusWorld = p.needleRadiusWorld;
    turtle.needles.needleAngleRad = p.needleAngleDegrees * std::numbers::pi / 180.0;
    turtle.needles.coneSpacingWorld = p.coneSpacingWorld;
    turtle.limits = limits.forest;

    Prototype out;
    out.name = p.name;
    out.model = forest::interpretTree(modules, turtle);
    if (p.heightWorld > 0) {
        const double grown = woodHeightWorld(out.model);
        if (!(grown > 0))
            throw InputError(key + ".height", "the grammar grows no wood to rescale to " +
                                                  std::to_string(p.heightWorld) + " m");
        scaleTreeWood(out.model, p.heightWorld / grown);
    }
    out.woodHeightWorld = woodHeightWorld(out.model);
    out.counts = forest::countTree(out.model);
    out.bytes = forest::prototypeBytes(out.model);
    out.needle = p.needle;
    out.bark = p.bark;
    out.barkUpperDiffuse = p.barkUpper ? p.barkUpper->diffuse : p.bark.diffuse;
    if (p.barkUpper)
        out.barkBandTree = glm::vec2(static_cast<float>(p.barkUpper->from * out.woodHeightWorld),
                                     static_cast<float>(p.barkUpper->to * out.woodHeightWorld));
    return out;
}

World buildWorld(const scene::Scene& scene, const WorldLimits& limits) {
    World w{terrain::FractalTerrain(scene.terrain), {}, {}, {}, {}, 0};
    for (std::size_t i = 0; i < scene.prototypes.size(); ++i)
        w.prototypes.push_back(buildPrototype(scene, i, limits));

    auto prototypeIndex = [&](const std::string& name, const std::string& keyForError) {
        for (std::size_t i = 0; i < scene.prototypes.size(); ++i)
            if (scene.prototypes[i].name == name) return static_cast<std::uint32_t>(i);
        throw InputError(scene.file + ": " + keyForError, "no prototype named '" + name + "'");
    };

    const scene::ForestSettings& f = scene.forest;
    forest::ForestSpec spec;
    spec.where = scene.file + ": forest";
    spec.count = f.count;
    spec.minSpacingWorld = f.minSpacingWorld;
    spec.minAltitudeWorld = f.altitudeRange.x;
    spec.maxAltitudeWorld = f.altitudeRange.y;
    spec.maxSlopeDeg = f.maxSlopeDegrees;
    spec.minScale = f.scaleRange.x;
    spec.maxScale = f.scaleRange.y;
    if (!f.prototypes.empty()) {
        // Only the named prototypes grow in the random forest, equally likely.
        spec.prototypeWeights.assign(scene.prototypes.size(), 0.0);
        for (std::size_t i = 0; i < f.prototypes.size(); ++i)
            spec.prototypeWeights[prototypeIndex(f.prototypes[i], "forest.prototypes[" + std::to_string(i) + "]")] = 1.0;
    } else if (!scene.prototypes.empty()) {
        spec.prototypeWeights.assign(scene.prototypes.size(), 1.0);
    }
    for (std::size_t i = 0; i < f.trees.size(); ++i) {
        const scene::ExplicitTree& e = f.trees[i];
        forest::TreeInstance t;
        t.position = {e.positionXZ.x, 0.0f, e.positionXZ.y}; // y: placeForest snaps to the terrain
        t.rotationY = e.rotationDegrees * std::numbers::pi_v<float> / 180.0f;
        t.scale = e.scale;
        t.prototype = prototypeIndex(e.prototype, "forest.trees[" + std::to_string(i) + "].prototype");
        spec.explicitInstances.push_back(t);
    }
    w.treesRequested = f.count + static_cast<std::int64_t>(f.trees.size());

    std::vector<forest::TreeCounts> counts;
    for (const Prototype& p : w.prototypes) counts.push_back(p.counts);
    if (w.treesRequested > 0)
        forest::checkLandscapeBudget(counts, w.treesRequested, limits.forest, scene.file + ": forest.count");

    const terrain::FractalTerrain& relief = w.terrain;
    forest::TerrainQuery query;
    query.extentWorld = scene.terrain.extentWorld;
    query.height = [&relief](float x, float z) { return relief.height(x, z); };
    query.normal = [&relief](float x, float z) { return relief.normal(x, z); };
    w.instances = forest::placeForest(spec, query, scene.seed, &w.placement, limits.forest);
    w.landscapeCounts = forest::countLandscape(counts, w.instances, limits.forest, scene.file + ": forest");
    return w;
}

glm::vec3 barkDiffuseAt(const Prototype& p, double yTree) {
    const double lo = p.barkBandTree.x, hi = p.barkBandTree.y;
    const double t = hi > lo ? std::clamp((yTree - lo) / (hi - lo), 0.0, 1.0) : (yTree >= lo ? 1.0 : 0.0);
    return glm::vec3(glm::dvec3(p.bark.diffuse) * (1.0 - t) + glm::dvec3(p.barkUpperDiffuse) * t);
}

glm::vec3 meanBarkDiffuse(const Prototype& p) {
    // Midpoint rule, 8 pieces a segment: a segment is a year's shoot at most, the band metres.
    constexpr int kPieces = 8;
    glm::dvec3 sum(0.0);
    double area = 0;
    for (const forest::BranchSegment& s : p.model.segments) {
        for (int k = 0; k < kPieces; ++k) {
            const double t = (k + 0.5) / kPieces;
            const double r = s.radiusBaseWorld + t * (s.radiusTopWorld - s.radiusBaseWorld);
            const double a = r * s.lengthWorld / kPieces;
            sum += a * glm::dvec3(barkDiffuseAt(p, s.base.y + t * s.lengthWorld * s.axis.y));
            area += a;
        }
    }
    return area > 0 ? glm::vec3(sum / area) : p.bark.diffuse;
}

} // namespace conifer::world
