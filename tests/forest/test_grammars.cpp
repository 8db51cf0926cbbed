// CPU only. The pine grammars of assets/grammars, derived by src/lsystem and drawn by the
// turtle: the counts the grammar files state in their headers (seed §5.1).
#include <cstdio>

#include <gtest/gtest.h>

#include "forest/counts.hpp"
#include "forest/tree.hpp"
#include "lsystem/derive.hpp"
#include "lsystem/grammar.hpp"

using namespace conifer;
using namespace conifer::forest;

namespace {

TreeModel drawGrammar(const std::string& name, const std::map<std::string, double>& overrides,
                      int needlesPerCone) {
    const lsystem::Grammar g =
        lsystem::loadGrammar(std::string(CONIFER_TEST_GRAMMAR_DIR) + "/" + name, overrides);
    TurtleParams p;
    p.sourceName = name;
    p.needles.needlesPerCone = needlesPerCone;
    return interpretTree(lsystem::derive(g, -1, 1), p);
}

} // namespace

TEST(PineGrammars, SimplePineHasTheSeedsCounts) {
    // Defaults: 8 secondary branches, mirrored -> 16, x 8 cones x 16 needles = 2048.
    const TreeCounts c = countTree(drawGrammar("simple_pine.lsys", {}, 16));
    std::printf("simple_pine: %lld twigs, %lld cones, %lld needles, %lld segments\n",
                static_cast<long long>(c.twigs), static_cast<long long>(c.cones),
                static_cast<long long>(c.needles), static_cast<long long>(c.segments()));
    EXPECT_EQ(c.twigs, 16);
    EXPECT_EQ(c.needles, 2048);
    EXPECT_EQ(c.order1Segments, 16);
    // Seed §5.1 case 1b and 1c: 16/8/20 and 24/8/16.
    EXPECT_EQ(countTree(drawGrammar("simple_pine.lsys", {{"NEEDLES", 20}}, 20)).needles, 2560);
    EXPECT_EQ(countTree(drawGrammar("simple_pine.lsys", {{"BRANCHES", 12}}, 16)).needles, 3072);
}

TEST(PineGrammars, ComplexPineHasItsStatedCounts) {
    // Stated in the file: 24 pairs, 48 branches x 8 cones x 16 needles = 6144 needles.
    const TreeModel t = drawGrammar("complex_pine.lsys", {}, 16);
    const TreeCounts c = countTree(t);
    std::printf("complex_pine: %lld twigs, %lld needles, segments %lld/%lld/%lld, bounding "
                "radius %.2f m\n",
                static_cast<long long>(c.twigs), static_cast<long long>(c.needles),
                static_cast<long long>(c.trunkSegments), static_cast<long long>(c.order1Segments),
                static_cast<long long>(c.order2Segments), t.sphereRadiusWorld);
    EXPECT_EQ(c.twigs, 48);
    EXPECT_EQ(c.needles, 6144);
    EXPECT_GT(c.order2Segments, 0);
    EXPECT_GT(t.bounds.max.y, 10.0); // a 14 m tree
}
