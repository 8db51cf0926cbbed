// World from scene files (CPU only): the seed §5.1 totals, placement on the §5.2 relief, the
// optional rescale, and the errors a scene can cause.
#include "core/error.hpp"
#include "forest/twig.hpp"
#include "scene/scene.hpp"
#include "world/level0_budget.hpp"
#include "world/world.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <glm/geometric.hpp>

using namespace conifer;

namespace {

scene::Scene sceneFile(const std::string& name) {
    return scene::loadScene(std::string(CONIFER_TEST_SCENES) + "/" + name);
}

// Needles of a world by brute force: enumerate every needle of every twig of each instance's
// prototype (the renderer uploads exactly these), independent of forest::countTree.
std::int64_t enumeratedNeedles(const world::World& w) {
    std::int64_t total = 0;
    for (const forest::TreeInstance& t : w.instances) {
        const forest::TreeModel& m = w.prototypes.at(t.prototype).model;
        for (const forest::TwigPlacement& twig : m.twigs)
            total += static_cast<std::int64_t>(forest::twigNeedles(m.cone, twig).size());
    }
    return total;
}

template <class F> std::string inputErrorWhere(F&& f) {
    try {
        f();
    } catch (const InputError& e) {
        return e.where() + " | " + e.reason();
    }
    return "<no InputError>";
}

const char* kMinimal = R"({
  "terrain": { "mountains": 1, "subdivisions": 4, "extent": 60, "height": 2 },
  "prototypes": [ { "name": "p", "grammar": "simple_pine.lsys" } ],
  "forest": { "trees": [ { "prototype": "p", "position": [3, -4] } ] }
})";

} // namespace

struct SeedTable {
    const char* scene;
    std::int64_t trees, branches, cones, needles;
};

class SeedSection51 : public ::testing::TestWithParam<SeedTable> {};

// Seed §5.1: per tree branches × cones per branch × needles per cone, times the trees. The
// paper prints 3840 for one 24/8/16 tree (= 24 × 8 × 20); the formula, the grammar and the
// four-tree row (12288 = 4 × 3072) all give 3072.
TEST_P(SeedSection51, WorldHasThePapersNeedleTotals) {
    const SeedTable t = GetParam();
    const world::World w = world::buildWorld(sceneFile(t.scene));
    EXPECT_EQ(static_cast<std::int64_t>(w.instances.size()), t.trees);
    EXPECT_EQ(w.landscapeCounts.twigs, t.branches);
    EXPECT_EQ(w.landscapeCounts.cones, t.cones);
    EXPECT_EQ(w.landscapeCounts.needles, t.needles);
    EXPECT_EQ(enumeratedNeedles(w), t.needles);
}

INSTANTIATE_TEST_SUITE_P(Tables, SeedSection51, ::testing::Values(
    SeedTable{"paper_5_1_one_16_8_16.json", 1, 16, 128, 2048},
    SeedTable{"paper_5_1_one_16_8_20.json", 1, 16, 128, 2560},
    SeedTable{"paper_5_1_one_24_8_16.json", 1, 24, 192, 3072},
    SeedTable{"paper_5_1_four_16_8_20.json", 4, 64, 512, 10240},
    SeedTable{"paper_5_1_four_16_8_16.json", 4, 64, 512, 8192},
    SeedTable{"paper_5_1_four_24_8_16.json", 4, 96, 768, 12288},
    SeedTable{"paper_5_1_four_24_8_20.json", 4, 96, 768, 15360}));

class SeedSection52 : public ::testing::TestWithParam<int> {};

// The §5.2 landscapes: every tree requested is placed, on the terrain, within the slope
// limit and at least min_spacing from every other.
TEST_P(SeedSection52, AllTreesPlacedOnTheRelief) {
    const int n = GetParam();
    const scene::Scene s = sceneFile("paper_5_2_" + std::to_string(n) + "_trees.json");
    const world::World w = world::buildWorld(s);
    EXPECT_EQ(w.terrain.mesh().triangleCount(), 1024u);
    EXPECT_EQ(w.treesRequested, n);
    EXPECT_EQ(w.placement.requested, n);
    ASSERT_EQ(static_cast<int>(w.instances.size()), n) << w.placement.message;
    EXPECT_EQ(w.landscapeCounts.needles, 2048LL * n);
    double closest = 1e30, steepestDeg = 0;
    for (std::size_t i = 0; i < w.instances.size(); ++i) {
        const glm::vec3 p = w.instances[i].position;
        EXPECT_NEAR(p.y, w.terrain.height(p.x, p.z), 1e-4);
        const glm::vec3 nrm = glm::normalize(w.terrain.normal(p.x, p.z));
        steepestDeg = std::max(steepestDeg, std::acos(static_cast<double>(nrm.y)) * 180.0 / M_PI);
        EXPECT_GE(w.instances[i].scale, 0.8f);
        EXPECT_LE(w.instances[i].scale, 1.2f);
        for (std::size_t j = 0; j < i; ++j) {
            const glm::vec3 q = w.instances[j].position;
            closest = std::min(closest, std::hypot(double(p.x - q.x), double(p.z - q.z)));
        }
    }
    EXPECT_GE(closest, 6.0 - 1e-4);
    EXPECT_LE(steepestDeg, 35.0 + 1e-3);
    RecordProperty("closest_pair_m", std::to_string(closest));
    RecordProperty("steepest_deg", std::to_string(steepestDeg));
}

INSTANTIATE_TEST_SUITE_P(Landscapes, SeedSection52, ::testing::Values(36, 40, 51, 68, 85, 102, 113, 204));

TEST(WorldCpu, SameSceneSameWorld) {
    const scene::Scene s = sceneFile("paper_5_2_68_trees.json");
    const world::World a = world::buildWorld(s), b = world::buildWorld(s);
    EXPECT_EQ(a.instances, b.instances);
    EXPECT_EQ(a.prototypes.at(0).model.twigs.size(), b.prototypes.at(0).model.twigs.size());
}

TEST(WorldCpu, ExplicitTreeStandsOnTheTerrain) {
    const scene::Scene s = scene::parseScene(kMinimal, "minimal.json", ".");
    const world::World w = world::buildWorld(s);
    ASSERT_EQ(w.instances.size(), 1u);
    EXPECT_FLOAT_EQ(w.instances[0].position.x, 3.0f);
    EXPECT_FLOAT_EQ(w.instances[0].position.z, -4.0f);
    EXPECT_NEAR(w.instances[0].position.y, w.terrain.height(3, -4), 1e-5);
    EXPECT_EQ(w.placement.explicitPlaced, 1);
}

// heightWorld rescales the wood and the twig positions, not the needles.
TEST(WorldCpu, HeightRescalesTheWoodOnly) {
    scene::Scene s = scene::parseScene(kMinimal, "minimal.json", ".");
    const world::Prototype grown = world::buildPrototype(s, 0);
    s.prototypes[0].heightWorld = 20.0;
    const world::Prototype scaled = world::buildPrototype(s, 0);
    EXPECT_NEAR(grown.woodHeightWorld, 12.0, 1e-9); // simple_pine.lsys HEIGHT
    EXPECT_NEAR(scaled.woodHeightWorld, 20.0, 1e-9);
    EXPECT_EQ(scaled.counts, grown.counts);
    const double f = 20.0 / 12.0;
    ASSERT_EQ(scaled.model.segments.size(), grown.model.segments.size());
    for (std::size_t i = 0; i < grown.model.segments.size(); ++i) {
        EXPECT_NEAR(scaled.model.segments[i].lengthWorld, f * grown.model.segments[i].lengthWorld, 1e-9);
        EXPECT_NEAR(scaled.model.segments[i].radiusBaseWorld, f * grown.model.segments[i].radiusBaseWorld, 1e-12);
    }
    // Needles keep their length; every needle tip lies inside the recomputed bounds.
    const forest::TreeModel& m = scaled.model;
    double tipLength = 0;
    for (const forest::TwigPlacement& twig : m.twigs) {
        const double span = twig.coneCount * forest::twigConeSpacingWorld(m.cone, twig);
        const forest::TwigPlacement& g = grown.model.twigs[&twig - m.twigs.data()];
        EXPECT_NEAR(span, f * g.coneCount * forest::twigConeSpacingWorld(grown.model.cone, g), 1e-9);
        for (const forest::Needle& n : forest::twigNeedles(m.cone, twig)) {
            tipLength = n.lengthWorld;
            const glm::dvec3 tip = n.tip();
            for (int k = 0; k < 3; ++k) {
                EXPECT_GE(tip[k], m.bounds.min[k] - 1e-12);
                EXPECT_LE(tip[k], m.bounds.max[k] + 1e-12);
            }
        }
    }
    EXPECT_DOUBLE_EQ(tipLength, s.prototypes[0].needleLengthWorld);
}

TEST(WorldCpu, PerConeDrivesTheGrammarsNeedles) {
    scene::Scene s = scene::parseScene(kMinimal, "minimal.json", ".");
    s.prototypes[0].needlesPerCone = 20; // NEEDLES not overridden: follows per_cone
    EXPECT_EQ(world::buildPrototype(s, 0).counts.needles, 16 * 8 * 20);
}

TEST(WorldCpu, NeedlesDefineDisagreeingWithPerConeIsBadInput) {
    scene::Scene s = scene::parseScene(kMinimal, "minimal.json", ".");
    s.prototypes[0].defines["NEEDLES"] = 20; // per_cone stays 16
    const std::string e = inputErrorWhere([&] { world::buildPrototype(s, 0); });
    EXPECT_NE(e.find("minimal.json: prototypes[0].defines.NEEDLES"), std::string::npos) << e;
}

TEST(WorldCpu, UnknownDefineNamesGrammarAndSceneKey) {
    scene::Scene s = scene::parseScene(kMinimal, "minimal.json", ".");
    s.prototypes[0].defines["BRANCHEZ"] = 3;
    const std::string e = inputErrorWhere([&] { world::buildPrototype(s, 0); });
    EXPECT_NE(e.find("BRANCHEZ"), std::string::npos) << e;
    EXPECT_NE(e.find("prototypes[0]"), std::string::npos) << e;
}

TEST(WorldCpu, UnknownPrototypeInSceneFileIsBadInput) {
    const std::string badTree = R"({
      "prototypes": [ { "name": "p", "grammar": "simple_pine.lsys" } ],
      "forest": { "trees": [ { "prototype": "q", "position": [0, 0] } ] } })";
    std::string e = inputErrorWhere([&] { scene::parseScene(badTree, "bad.json", "."); });
    EXPECT_NE(e.find("bad.json: forest.trees[0].prototype"), std::string::npos) << e;
    const std::string badList = R"({
      "prototypes": [ { "name": "p", "grammar": "simple_pine.lsys" } ],
      "forest": { "count": 3, "prototypes": ["p", "nope"] } })";
    e = inputErrorWhere([&] { scene::parseScene(badList, "bad.json", "."); });
    EXPECT_NE(e.find("bad.json: forest.prototypes[1]"), std::string::npos) << e;
}

// A Scene assembled in code (not through the parser) is checked again by the world.
TEST(WorldCpu, UnknownPrototypeInSceneStructIsBadInput) {
    scene::Scene s = scene::parseScene(kMinimal, "minimal.json", ".");
    s.forest.trees[0].prototype = "gone";
    const std::string e = inputErrorWhere([&] { world::buildWorld(s); });
    EXPECT_NE(e.find("minimal.json: forest.trees[0].prototype"), std::string::npos) << e;
}

TEST(WorldCpu, ForestOverTheNeedleBudgetIsRefusedBeforePlacement) {
    scene::Scene s = sceneFile("paper_5_2_204_trees.json");
    world::WorldLimits limits;
    limits.forest.maxNeedlesPerLandscape = 100 * 2048; // 204 trees ask for 417792
    const std::string e = inputErrorWhere([&] { world::buildWorld(s, limits); });
    EXPECT_NE(e.find("forest.count"), std::string::npos) << e;
}

TEST(WorldCpu, CrowdedForestPlacesWhatFitsAndSaysSo) {
    scene::Scene s = scene::parseScene(kMinimal, "minimal.json", ".");
    s.forest.count = 500;
    s.forest.minSpacingWorld = 10; // 60 m x 60 m fits about 40
    const world::World w = world::buildWorld(s);
    EXPECT_EQ(w.treesRequested, 501);
    EXPECT_LT(w.placement.placed, 500);
    EXPECT_GT(w.placement.placed, 10);
    EXPECT_FALSE(w.placement.message.empty());
    EXPECT_EQ(static_cast<std::int64_t>(w.instances.size()), w.placement.placed + 1);
}

// The species scenes (docs/species.md): a mature tree of each species carries >= 1e5 needles;
// the stand has >= 10 000 trees of both species at 400-1000 trees per hectare on the relief,
// each prototype a different tree (its own seed); level 0 of the stand is estimated at hours
// (world/level0_budget.hpp), of one tree at seconds.
TEST(WorldCpu, SpeciesScenesAndTheStand) {
    for (const char* file : {"scots_pine.json", "norway_spruce.json"}) {
        const world::World w = world::buildWorld(sceneFile(file));
        EXPECT_GE(w.prototypes.at(0).counts.needles, 100'000) << file;
        EXPECT_LT(world::estimateLevel0(w, 1).seconds, 60.0) << file;
    }
    const scene::Scene s = sceneFile("forest_stand.json");
    const world::World w = world::buildWorld(s);
    ASSERT_GE(w.instances.size(), 10'000u) << w.placement.message;
    const double hectares = s.terrain.extentWorld * s.terrain.extentWorld / 1e4;
    const double density = static_cast<double>(w.instances.size()) / hectares;
    std::printf("[species] stand: %zu trees on %.1f ha, %.0f per ha, %lld needles, level 0 %s\n", w.instances.size(),
                hectares, density, static_cast<long long>(w.landscapeCounts.needles),
                world::describeLevel0(world::estimateLevel0(w, 1)).c_str());
    EXPECT_GE(density, 400.0);
    EXPECT_LE(density, 1000.0);
    std::size_t pines = 0, spruces = 0;
    for (const forest::TreeInstance& t : w.instances) {
        const std::string& g = s.prototypes.at(t.prototype).grammar.filename().string();
        pines += g == "scots_pine.lsys";
        spruces += g == "norway_spruce.lsys";
    }
    EXPECT_GT(pines, 3000u);
    EXPECT_GT(spruces, 3000u);
    // Variants of one species are different trees.
    EXPECT_NE(w.prototypes.at(0).counts.needles, w.prototypes.at(1).counts.needles);
    EXPECT_GT(world::estimateLevel0(w, 1).seconds, 3600.0);
    // The walk sees the same stand from 1.7 m above the ground.
    const scene::Scene walk = sceneFile("forest_walk.json");
    EXPECT_EQ(walk.forest.count, s.forest.count);
    EXPECT_NEAR(walk.camera.eye.y - w.terrain.height(walk.camera.eye.x, walk.camera.eye.z), 1.7, 0.01);
}

// The bark's colour by height (scene key "bark_upper"): its band in tree space, the colour at
// heights below, inside and above it, and level 4's mean against brute-force integration over
// the wood's lateral area (2 pi r per unit length, 400 pieces a segment). The shipped pine has
// the two colours; a prototype without the key has one.
TEST(WorldCpu, BarkByHeightAndItsMeanOverTheWood) {
    const scene::Scene s = sceneFile("scots_pine_young.json");
    ASSERT_TRUE(s.prototypes.at(0).barkUpper.has_value());
    const world::World w = world::buildWorld(s);
    const world::Prototype& p = w.prototypes.at(0);
    const scene::TreePrototype::BarkUpper& u = *s.prototypes[0].barkUpper;
    EXPECT_NEAR(p.barkBandTree.x, u.from * p.woodHeightWorld, 1e-4);
    EXPECT_NEAR(p.barkBandTree.y, u.to * p.woodHeightWorld, 1e-4);
    ASSERT_LT(p.barkBandTree.x, p.barkBandTree.y);
    const auto near = [](glm::vec3 a, glm::vec3 b) { return glm::length(a - b) < 1e-6f; };
    EXPECT_TRUE(near(world::barkDiffuseAt(p, 0.0), p.bark.diffuse));
    EXPECT_TRUE(near(world::barkDiffuseAt(p, p.woodHeightWorld), u.diffuse));
    EXPECT_TRUE(near(world::barkDiffuseAt(p, 0.5 * (p.barkBandTree.x + p.barkBandTree.y)),
                     0.5f * (p.bark.diffuse + u.diffuse)));
    glm::dvec3 sum(0.0);
    double area = 0;
    for (const forest::BranchSegment& g : p.model.segments)
        for (int k = 0; k < 400; ++k) {
            const double t = (k + 0.5) / 400, r = g.radiusBaseWorld + t * (g.radiusTopWorld - g.radiusBaseWorld);
            const double a = 2 * M_PI * r * g.lengthWorld / 400;
            sum += a * glm::dvec3(world::barkDiffuseAt(p, g.base.y + t * g.lengthWorld * g.axis.y));
            area += a;
        }
    const glm::dvec3 brute = sum / area, mean(world::meanBarkDiffuse(p));
    std::printf("[bark] young Scots pine: band %.2f-%.2f m of %.2f m, mean bark (%.4f %.4f %.4f), brute force "
                "(%.4f %.4f %.4f)\n", p.barkBandTree.x, p.barkBandTree.y, p.woodHeightWorld, mean.x, mean.y, mean.z,
                brute.x, brute.y, brute.z);
    EXPECT_LT(glm::length(mean - brute), 1e-3);
    // Strictly between the two colours: both barks show.
    EXPECT_GT(glm::length(mean - glm::dvec3(p.bark.diffuse)), 0.01);
    EXPECT_GT(glm::length(mean - glm::dvec3(u.diffuse)), 0.01);
    // One colour without the key.
    const world::World one = world::buildWorld(sceneFile("norway_spruce_young.json"));
    EXPECT_TRUE(near(one.prototypes[0].barkUpperDiffuse, one.prototypes[0].bark.diffuse));
    EXPECT_TRUE(near(world::meanBarkDiffuse(one.prototypes[0]), one.prototypes[0].bark.diffuse));
}
