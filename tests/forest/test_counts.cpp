// CPU only. The counts of seed §5.1, by the seed's formula and by walking hand-built trees of
// the same shape, and the prototype/instance bytes.
#include <cstdio>

#include <gtest/gtest.h>

#include "core/error.hpp"
#include "forest/counts.hpp"

using namespace conifer;
using namespace conifer::forest;
using conifer::lsystem::ModuleString;

namespace {

// A trunk with `branches` needle-bearing branches in mirrored pairs (M1 L1 / M2 L2), each
// carrying one twig of `cones` cones: the seed's tree of §5.1.
TreeModel seedTree(int branches, int cones, int needlesPerCone) {
    ModuleString s{{"N", {4}}};
    for (int i = 0; i < branches / 2; ++i) {
        s.push_back({"[", {}});
        s.push_back({"+", {45}});
        s.push_back({"M1", {1}});
        s.push_back({"L1", {double(cones)}});
        s.push_back({"]", {}});
        s.push_back({"[", {}});
        s.push_back({"-", {45}});
        s.push_back({"M2", {1}});
        s.push_back({"L2", {double(cones)}});
        s.push_back({"]", {}});
        s.push_back({"/", {90}});
        s.push_back({"N", {0.5}});
    }
    TurtleParams p;
    p.needles.needlesPerCone = needlesPerCone;
    return interpretTree(s, p);
}

} // namespace

struct SeedRow {
    int trees, branches, cones, needlesPerCone;
    std::int64_t printed;  // Nb_feuilles total as printed in seed §5.1
    std::int64_t expected; // by the seed's own formula
};

// Seed §5.1 tables. Row (c) of the one-tree table prints 3840 (= 24·8·20) for 24/8/16; the
// formula gives 3072, and the four-tree row 24/8/16 prints 12288 = 4·3072.
TEST(SeedCounts, TablesOfSection5_1) {
    const SeedRow rows[] = {
        {1, 16, 8, 16, 2048, 2048},   {1, 16, 8, 20, 2560, 2560},   {1, 24, 8, 16, 3840, 3072},
        {4, 16, 8, 20, 10240, 10240}, {4, 16, 8, 16, 8192, 8192},   {4, 24, 8, 16, 12288, 12288},
        {4, 24, 8, 20, 15360, 15360},
    };
    for (const SeedRow& r : rows) {
        const TreeCounts formula = seedCounts(r.branches, r.cones, r.needlesPerCone, r.trees);
        EXPECT_EQ(formula.needles, r.expected);
        if (r.printed != r.expected) {
            EXPECT_EQ(r.printed, std::int64_t{24} * 8 * 20);
        }
        EXPECT_EQ(formula.cones, std::int64_t{r.trees} * r.branches * r.cones);

        // The same from a real tree model and a landscape of its instances.
        const TreeModel tree = seedTree(r.branches, r.cones, r.needlesPerCone);
        const TreeCounts one = countTree(tree);
        EXPECT_EQ(one.twigs, r.branches);
        EXPECT_EQ(one.cones, std::int64_t{r.branches} * r.cones);
        EXPECT_EQ(one.needles * r.trees, r.expected);
        EXPECT_EQ(one.trunkSegments, 1 + r.branches / 2);
        EXPECT_EQ(one.order1Segments, r.branches);
        EXPECT_EQ(one.order2Segments, 0);
        const std::vector<TreeInstance> instances(static_cast<std::size_t>(r.trees));
        const TreeCounts landscape = countLandscape({one}, instances);
        EXPECT_EQ(landscape.needles, r.expected);
        EXPECT_EQ(landscape.segments(), one.segments() * r.trees);
        std::printf("%d tree(s) %d/%d/%d: %lld needles (seed prints %lld)\n", r.trees, r.branches,
                    r.cones, r.needlesPerCone, static_cast<long long>(landscape.needles),
                    static_cast<long long>(r.printed));
    }
}

TEST(SeedCounts, PrototypeBytesVersusInstanceBytes) {
    const TreeModel tree = seedTree(24, 8, 20);
    const PrototypeBytes b = prototypeBytes(tree);
    const TreeCounts c = countTree(tree);
    EXPECT_EQ(b.segmentBytes, c.segments() * std::int64_t(sizeof(BranchSegment)));
    EXPECT_EQ(b.twigBytes, 24 * std::int64_t(sizeof(TwigPlacement)));
    EXPECT_EQ(b.explicitNeedleBytes, 3840 * std::int64_t(sizeof(Needle)));
    EXPECT_EQ(b.instanceBytes, 36);
    std::printf("24/8/20 prototype: %lld B wood, %lld B twigs, %lld B explicit needles; "
                "instance %lld B\n",
                static_cast<long long>(b.segmentBytes), static_cast<long long>(b.twigBytes),
                static_cast<long long>(b.explicitNeedleBytes),
                static_cast<long long>(b.instanceBytes));
}

TEST(SeedCounts, LandscapeLimits) {
    const TreeCounts one = seedCounts(24, 8, 20); // 3840 needles
    ForestLimits limits;
    limits.maxNeedlesPerLandscape = 1'000'000;
    EXPECT_NO_THROW(checkLandscapeBudget({one}, 260, limits, "scene.json: forest"));
    try {
        checkLandscapeBudget({one}, 261, limits, "scene.json: forest"); // 1002240 needles
        ADD_FAILURE();
    } catch (const InputError& e) {
        EXPECT_EQ(e.where(), "scene.json: forest");
        EXPECT_NE(e.reason().find("3840"), std::string::npos) << e.what();
        EXPECT_NE(e.reason().find("1000000"), std::string::npos) << e.what();
    }
    limits.maxTrees = 100;
    EXPECT_THROW(checkLandscapeBudget({one}, 101, limits, "f"), InputError);
    limits = {};
    limits.maxNeedlesPerLandscape = 7000;
    EXPECT_THROW(countLandscape({one}, std::vector<TreeInstance>(2), limits), InputError);
    std::vector<TreeInstance> bad(1);
    bad[0].prototype = 1;
    EXPECT_THROW(countLandscape({one}, bad), InputError);
}
