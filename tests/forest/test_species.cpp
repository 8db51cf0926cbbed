// CPU only. The species grammars (assets/grammars/scots_pine.lsys, norway_spruce.lsys)
// derived by src/lsystem and drawn by the turtle: the needle counts of young and mature trees
// (>= 1e5 needles a mature tree), the heights of their growth curves, the crown shapes a
// forester checks (a pine's bare bole under a short crown, a young tree's cone, a spruce's
// crown to the ground when open-grown), the habit of the branches (a pine's order-2 shoots in
// the branch plane, a spruce's hanging: the comb), and that every seed grows another tree.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include <gtest/gtest.h>

#include "forest/counts.hpp"
#include "forest/tree.hpp"
#include "lsystem/derive.hpp"
#include "lsystem/grammar.hpp"

using namespace conifer;
using namespace conifer::forest;

namespace {

struct Species {
    const char* grammar;
    int needlesPerCone;
    double needleLength, needleRadius, angleDeg;
};
const Species kPine{"scots_pine.lsys", 16, 0.055, 0.0009, 40};
const Species kSpruce{"norway_spruce.lsys", 16, 0.025, 0.0006, 60};

struct Grown {
    TreeModel tree;
    lsystem::Grammar grammar;
};

Grown grow(const Species& sp, const std::map<std::string, double>& defines, std::uint64_t seed = 1) {
    Grown g;
    g.grammar = lsystem::loadGrammar(std::string(CONIFER_TEST_GRAMMAR_DIR) + "/" + sp.grammar, defines);
    TurtleParams p;
    p.sourceName = sp.grammar;
    p.needles.needlesPerCone = sp.needlesPerCone;
    p.needles.needleLengthWorld = sp.needleLength;
    p.needles.needleRadiusWorld = sp.needleRadius;
    p.needles.needleAngleRad = sp.angleDeg * 3.14159265358979323846 / 180;
    g.tree = interpretTree(lsystem::derive(g.grammar, -1, seed), p);
    return g;
}

double topOf(const TreeModel& t, bool trunkOnly = false) {
    double top = 0;
    for (const BranchSegment& s : t.segments)
        if (!trunkOnly || s.order == 0) top = std::max(top, s.top().y);
    return top;
}

// Horizontal distance of each twig's base from the trunk, binned by height fraction.
double crownRadiusBetween(const TreeModel& t, double lo, double hi) {
    double r = 0;
    for (const TwigPlacement& w : t.twigs)
        if (w.base.y >= lo && w.base.y < hi) r = std::max(r, std::hypot(w.base.x, w.base.z));
    return r;
}

void print(const char* what, const Grown& g) {
    const TreeCounts c = countTree(g.tree);
    std::printf("[species] %s: height %.1f m, %lld twigs, %lld cones, %lld needles, segments %lld/%lld/%lld\n", what,
                topOf(g.tree), static_cast<long long>(c.twigs), static_cast<long long>(c.cones),
                static_cast<long long>(c.needles), static_cast<long long>(c.trunkSegments),
                static_cast<long long>(c.order1Segments), static_cast<long long>(c.order2Segments));
}

} // namespace

TEST(SpeciesGrammars, MatureTreesCarryAtLeast1e5Needles) {
    for (const Species* sp : {&kPine, &kSpruce}) {
        const Grown mature = grow(*sp, {});
        print(sp->grammar, mature);
        EXPECT_GE(countTree(mature.tree).needles, 100'000) << sp->grammar;
        // Young trees have fewer, but still many more than the seed's 2048.
        const Grown young = grow(*sp, {{"AGE", 15}, {"CROWN_RATIO", 0.9}});
        print("young", young);
        EXPECT_GT(countTree(young.tree).needles, 5'000) << sp->grammar;
        EXPECT_LT(countTree(young.tree).needles, countTree(mature.tree).needles) << sp->grammar;
    }
}

TEST(SpeciesGrammars, HeightsFollowTheGrowthCurves) {
    // The grammars' Chapman-Richards curves: the trunk's top is HT (within the leader's
    // last segment; the needles are not wood).
    for (const Species* sp : {&kPine, &kSpruce})
        for (double age : {15.0, 30.0, 80.0}) {
            const Grown g = grow(*sp, {{"AGE", age}});
            EXPECT_NEAR(topOf(g.tree, true), g.grammar.constant("HT"), 1e-6) << sp->grammar << " age " << age;
        }
    EXPECT_NEAR(grow(kPine, {}).grammar.constant("HT"), 24.0, 1.0);   // Scots pine at 80 years
    EXPECT_NEAR(grow(kSpruce, {}).grammar.constant("HT"), 30.0, 1.5); // Norway spruce at 80
    EXPECT_NEAR(grow(kPine, {{"AGE", 15}}).grammar.constant("HT"), 6.6, 0.5);
}

TEST(SpeciesGrammars, CrownBaseAndBareBole) {
    for (const Species* sp : {&kPine, &kSpruce})
        for (double ratio : {0.35, 0.6}) {
            const Grown g = grow(*sp, {{"CROWN_RATIO", ratio}});
            const double base = g.grammar.constant("CROWN_BASE"), dead = g.grammar.constant("DEAD_ZONE");
            // No needles below the crown base (order-1 branches droop by at most ~2 m there),
            // no branch at all below the dead zone: the bole is bare.
            double lowestTwig = 1e9, lowestBranch = 1e9;
            for (const TwigPlacement& w : g.tree.twigs) lowestTwig = std::min(lowestTwig, w.base.y);
            for (const BranchSegment& s : g.tree.segments)
                if (s.order > 0) lowestBranch = std::min(lowestBranch, std::min(s.base.y, s.top().y));
            std::printf("[species] %s crown ratio %.2f: crown base %.1f m, lowest needles %.1f m, lowest branch %.1f m\n",
                        sp->grammar, ratio, base, lowestTwig, lowestBranch);
            EXPECT_GT(lowestTwig, base - 2.5) << sp->grammar;
            EXPECT_GT(lowestBranch, base - dead - 0.6) << sp->grammar;
            // And the crown does reach down to near its base (the live branches are there).
            EXPECT_LT(lowestTwig, base + 0.15 * (topOf(g.tree) - base)) << sp->grammar;
        }
}

TEST(SpeciesGrammars, YoungTreesAreConicalOldPinesRounded) {
    for (const Species* sp : {&kPine, &kSpruce}) {
        const Grown young = grow(*sp, {{"AGE", 15}, {"CROWN_RATIO", 1}});
        const double h = topOf(young.tree);
        const double low = crownRadiusBetween(young.tree, 0.1 * h, 0.35 * h);
        const double mid = crownRadiusBetween(young.tree, 0.35 * h, 0.65 * h);
        const double high = crownRadiusBetween(young.tree, 0.65 * h, 0.95 * h);
        std::printf("[species] young %s: crown radius %.2f / %.2f / %.2f m low / mid / high\n", sp->grammar, low,
                    mid, high);
        EXPECT_GT(low, mid) << sp->grammar;
        EXPECT_GT(mid, high) << sp->grammar;
    }
    // An old pine's crown: its widest part is no longer at the base but in its upper half
    // (rounded), and the top is flat: the top metre of the crown is wide.
    const Grown old = grow(kPine, {});
    const double h = topOf(old.tree), base = old.grammar.constant("CROWN_BASE"), len = h - base;
    const double lower = crownRadiusBetween(old.tree, base, base + 0.5 * len);
    const double upper = crownRadiusBetween(old.tree, base + 0.5 * len, h - 1.0);
    std::printf("[species] old pine: crown radius %.2f m lower half, %.2f m upper half\n", lower, upper);
    EXPECT_GT(upper, 0.75 * lower);
}

TEST(SpeciesGrammars, BranchHabitPineFlatSpruceComb) {
    // Length-weighted mean of the vertical component of the order-2 segments' direction: a
    // pine's shoots spread in the plane of their branch (about horizontal), a spruce's
    // branchlets hang (the comb).
    auto meanY = [](const TreeModel& t) {
        double sum = 0, length = 0;
        for (const BranchSegment& s : t.segments)
            if (s.order == 2) {
                sum += s.axis.y * s.lengthWorld;
                length += s.lengthWorld;
            }
        return length > 0 ? sum / length : 0.0;
    };
    const double pine = meanY(grow(kPine, {}).tree), spruce = meanY(grow(kSpruce, {}).tree);
    std::printf("[species] order-2 mean direction y: pine %.3f, spruce %.3f\n", pine, spruce);
    EXPECT_GT(pine, -0.2);
    EXPECT_LT(spruce, -0.5);
}

TEST(SpeciesGrammars, EverySeedGrowsAnotherTree) {
    for (const Species* sp : {&kPine, &kSpruce}) {
        const TreeCounts a = countTree(grow(*sp, {{"AGE", 30}}, 1).tree);
        const TreeCounts again = countTree(grow(*sp, {{"AGE", 30}}, 1).tree);
        const TreeCounts b = countTree(grow(*sp, {{"AGE", 30}}, 2).tree);
        EXPECT_EQ(a.needles, again.needles);
        EXPECT_EQ(a.twigs, again.twigs);
        EXPECT_NE(a.needles, b.needles) << sp->grammar;
        // ... but the same species: measured 1.29x between seeds 1 and 2 of a 30-year pine
        // (which branches survive, how many a whorl has, each branch's vigour).
        EXPECT_NEAR(static_cast<double>(b.needles) / a.needles, 1.0, 0.4) << sp->grammar;
    }
}
