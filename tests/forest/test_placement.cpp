// CPU only. Placement of trees on a terrain: determinism, spacing, altitude and slope limits,
// uniformity (chi-square), prototypes and attributes, an impossible count, bad specs.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>

#include <gtest/gtest.h>

#include "core/error.hpp"
#include "forest/placement.hpp"

using namespace conifer;
using namespace conifer::forest;

namespace {

TerrainQuery flat(double extent) {
    return {extent, [](float, float) { return 0.0f; },
            [](float, float) { return glm::vec3(0, 1, 0); }};
}

// y = 0.1·x: a 5.7° ramp, altitude −50 .. 50 on 1 km.
TerrainQuery ramp(double extent) {
    return {extent, [](float x, float) { return 0.1f * x; },
            [](float, float) { return glm::vec3(-0.1f, 1, 0); }};
}

// y = 0.001·x²: slope atan(0.002·|x|), 30° at |x| = tan 30° / 0.002 = 288.7 m.
TerrainQuery valley(double extent) {
    return {extent, [](float x, float) { return 0.001f * x * x; },
            [](float x, float) { return glm::vec3(-0.002f * x, 1, 0); }};
}

} // namespace

TEST(Placement, SameSeedSameForest) {
    ForestSpec spec;
    spec.count = 500;
    spec.minSpacingWorld = 5;
    spec.minScale = 0.8;
    spec.maxScale = 1.2;
    spec.colourVariation = 0.1;
    spec.prototypeWeights = {1, 2};
    const auto a = placeForest(spec, ramp(1000), 7);
    const auto b = placeForest(spec, ramp(1000), 7);
    const auto c = placeForest(spec, ramp(1000), 8);
    ASSERT_EQ(a.size(), 500u);
    EXPECT_EQ(a, b);
    EXPECT_NE(a, c);
}

TEST(Placement, MinimumSpacingIsRespected) {
    ForestSpec spec;
    spec.count = 3000;
    spec.minSpacingWorld = 12;
    spec.explicitInstances.push_back({{10, 0, 10}, 0, 1, 0, {1, 1, 1}});
    PlacementReport report;
    const auto trees = placeForest(spec, flat(1000), 3, &report);
    ASSERT_EQ(trees.size(), 3001u) << report.message;
    double closest = 1e9;
    for (std::size_t i = 0; i < trees.size(); ++i)
        for (std::size_t j = i + 1; j < trees.size(); ++j)
            closest = std::min<double>(closest, std::hypot(trees[i].position.x - trees[j].position.x,
                                                           trees[i].position.z - trees[j].position.z));
    std::printf("3001 trees at >= 12 m: closest pair %.3f m, %lld spacing rejections\n", closest,
                static_cast<long long>(report.rejectedSpacing));
    EXPECT_GE(closest, 12.0 - 1e-3); // positions are stored as float
    EXPECT_GT(report.rejectedSpacing, 0);
    EXPECT_EQ(trees[0].position, glm::vec3(10, 0, 10)); // explicit first, as given
}

TEST(Placement, AltitudeAndSlopeLimitsAreRespected) {
    ForestSpec spec;
    spec.count = 2000;
    spec.minAltitudeWorld = 0;
    spec.maxAltitudeWorld = 20;
    PlacementReport report;
    const auto onRamp = placeForest(spec, ramp(1000), 11, &report);
    ASSERT_EQ(onRamp.size(), 2000u);
    float lo = 1e9f, hi = -1e9f;
    for (const TreeInstance& t : onRamp) {
        EXPECT_FLOAT_EQ(t.position.y, 0.1f * t.position.x); // stands on the surface
        lo = std::min(lo, t.position.y);
        hi = std::max(hi, t.position.y);
    }
    EXPECT_GE(lo, 0.0f);
    EXPECT_LE(hi, 20.0f);
    EXPECT_GT(report.rejectedAltitude, 0);
    // 20 % of the ramp is in range, so about 4 candidates per tree.
    std::printf("altitude 0..20 m: %lld candidates for 2000 trees, heights %.3f..%.3f\n",
                static_cast<long long>(report.attempts), lo, hi);

    ForestSpec slope;
    slope.count = 2000;
    slope.maxSlopeDeg = 30;
    const auto inValley = placeForest(slope, valley(1000), 12, &report);
    ASSERT_EQ(inValley.size(), 2000u);
    const double xMax = std::tan(30 * std::numbers::pi / 180) / 0.002;
    double worst = 0;
    int left = 0;
    for (const TreeInstance& t : inValley) {
        const double slopeDeg = std::atan(0.002 * std::abs(t.position.x)) * 180 / std::numbers::pi;
        worst = std::max(worst, slopeDeg);
        EXPECT_LE(std::abs(t.position.x), xMax + 1e-3);
        left += t.position.x < 0;
    }
    EXPECT_LE(worst, 30.0 + 1e-4);
    EXPECT_GT(worst, 29.5); // the limit is reached, not over-restricted
    EXPECT_GT(left, 800);   // both flanks
    EXPECT_LT(left, 1200);
    EXPECT_GT(report.rejectedSlope, 0);
}

// Chi-square test of uniformity on a flat terrain: 10 × 10 bins, 20000 trees, 99 degrees of
// freedom; the 0.1 % critical value is 148.2.
TEST(Placement, PositionsAreUniform) {
    for (double spacing : {0.0, 3.0}) {
        ForestSpec spec;
        spec.count = 20000;
        spec.minSpacingWorld = spacing;
        const auto trees = placeForest(spec, flat(1000), 2024);
        ASSERT_EQ(trees.size(), 20000u);
        std::vector<int> bins(100, 0);
        for (const TreeInstance& t : trees) {
            const int i = std::min(9, static_cast<int>((t.position.x + 500) / 100));
            const int j = std::min(9, static_cast<int>((t.position.z + 500) / 100));
            ++bins[static_cast<std::size_t>(j * 10 + i)];
        }
        double chi2 = 0;
        for (int n : bins) chi2 += (n - 200.0) * (n - 200.0) / 200.0;
        std::printf("spacing %.0f m: chi-square %.1f (99 dof, 0.1%% critical 148.2)\n", spacing,
                    chi2);
        EXPECT_LT(chi2, 148.2);
    }
}

TEST(Placement, AttributesAndPrototypes) {
    ForestSpec spec;
    spec.count = 4000;
    spec.minScale = 0.5;
    spec.maxScale = 2;
    spec.colourVariation = 0.2;
    spec.prototypeWeights = {1, 0, 3};
    const auto trees = placeForest(spec, flat(1000), 5);
    int counts[3] = {0, 0, 0};
    for (const TreeInstance& t : trees) {
        ASSERT_LT(t.prototype, 3u);
        ++counts[t.prototype];
        EXPECT_GE(t.scale, 0.5f);
        EXPECT_LE(t.scale, 2.0f);
        EXPECT_GE(t.rotationY, 0.0f);
        EXPECT_LT(t.rotationY, float(2 * std::numbers::pi) + 1e-6f);
        for (int c = 0; c < 3; ++c) {
            EXPECT_GE(t.tint[c], 0.8f - 1e-6f);
            EXPECT_LE(t.tint[c], 1.2f + 1e-6f);
        }
    }
    EXPECT_EQ(counts[1], 0);
    // Binomial(4000, 0.75): mean 3000, σ = 27.4; 4σ.
    EXPECT_NEAR(counts[2], 3000, 110);
    spec.randomRotation = false;
    for (const TreeInstance& t : placeForest(spec, flat(1000), 5)) EXPECT_EQ(t.rotationY, 0.0f);
}

TEST(Placement, ImpossibleCountStopsQuicklyWithAReport) {
    ForestSpec spec;
    spec.count = 10000; // 100 m × 100 m at 10 m spacing holds at most ~115 trees
    spec.minSpacingWorld = 10;
    PlacementReport report;
    const auto start = std::chrono::steady_clock::now();
    const auto trees = placeForest(spec, flat(100), 9, &report);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::printf("impossible count: %zu trees in %.3f s; %s\n", trees.size(), seconds,
                report.message.c_str());
    EXPECT_LT(seconds, 2.0);
    EXPECT_EQ(report.requested, 10000);
    EXPECT_EQ(report.placed, static_cast<std::int64_t>(trees.size()));
    EXPECT_GT(report.placed, 50);
    EXPECT_LE(report.placed, 116);
    EXPECT_EQ(report.attempts, 10000 * spec.attemptsPerTree);
    EXPECT_NE(report.message.find("placed " + std::to_string(trees.size()) + " of 10000"),
              std::string::npos);
    EXPECT_NE(report.message.find("at most about 115"), std::string::npos) << report.message;
}

TEST(Placement, DensityAndBadSpecs) {
    ForestSpec spec;
    spec.densityPerKm2 = 100;
    EXPECT_EQ(requestedTreeCount(spec, 2000), 400);
    EXPECT_EQ(placeForest(spec, flat(2000), 1).size(), 400u);

    const auto expectKey = [](const ForestSpec& s, const std::string& key,
                              const TerrainQuery& terrain) {
        try {
            placeForest(s, terrain, 1);
            ADD_FAILURE() << "no error for " << key;
        } catch (const InputError& e) {
            EXPECT_EQ(e.where(), key) << e.what();
        }
    };
    ForestSpec s;
    s.where = "scene.json: forest";
    s.count = 10;
    s.densityPerKm2 = 5;
    expectKey(s, "scene.json: forest", flat(100));
    s = {};
    s.where = "f";
    s.count = 2'000'000; // over maxTrees
    try {
        placeForest(s, flat(100), 1);
        ADD_FAILURE();
    } catch (const InputError& e) {
        EXPECT_EQ(e.where(), "f.count");
        EXPECT_NE(e.reason().find("2000000"), std::string::npos);
        EXPECT_NE(e.reason().find("1000000"), std::string::npos);
    }
    s = {};
    s.where = "f";
    s.minScale = 2;
    s.maxScale = 1;
    expectKey(s, "f.minScale", flat(100));
    s = {};
    s.where = "f";
    s.maxSlopeDeg = 95;
    expectKey(s, "f.maxSlopeDeg", flat(100));
    s = {};
    s.where = "f";
    s.minSpacingWorld = -1;
    expectKey(s, "f.minSpacingWorld", flat(100));
    s = {};
    s.where = "f";
    s.prototypeWeights = {0, 0};
    expectKey(s, "f.prototypeWeights", flat(100));
    s = {};
    s.where = "f";
    s.explicitInstances.push_back({{60, 0, 0}, 0, 1, 0, {1, 1, 1}});
    expectKey(s, "f.instances[0].position", flat(100));
    s.explicitInstances[0].position.x = 3;
    s.explicitInstances[0].prototype = 2;
    expectKey(s, "f.instances[0].prototype", flat(100));
    s = {};
    s.where = "f";
    s.count = 1;
    expectKey(s, "f: terrain", {0, {}, {}});
    TerrainQuery holes = flat(100);
    holes.height = [](float, float) { return NAN; };
    expectKey(s, "f: terrain", holes);

    // A single hand-placed tree stands on the surface.
    ForestSpec single;
    single.explicitInstances.push_back({{30, 99, -20}, 1.5f, 2, 0, {1, 1, 1}});
    const auto one = placeForest(single, ramp(100), 1);
    ASSERT_EQ(one.size(), 1u);
    EXPECT_FLOAT_EQ(one[0].position.y, 3.0f);
    EXPECT_EQ(one[0].rotationY, 1.5f);
}
