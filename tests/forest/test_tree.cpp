// CPU only. The turtle on hand-built ModuleStrings: known geometry, brackets, orders, radii,
// twigs, bounds, and bad modules.
#include <chrono>
#include <cmath>
#include <numbers>

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include "core/error.hpp"
#include "forest/tree.hpp"

using namespace conifer;
using namespace conifer::forest;
using conifer::lsystem::Module;
using conifer::lsystem::ModuleString;

namespace {

void expectNear(const glm::dvec3& a, const glm::dvec3& b, double tol = 1e-12) {
    EXPECT_NEAR(a.x, b.x, tol);
    EXPECT_NEAR(a.y, b.y, tol);
    EXPECT_NEAR(a.z, b.z, tol);
}

glm::dvec3 endOf(const ModuleString& s) {
    const TreeModel t = interpretTree(s, {});
    return t.segments.back().top();
}

} // namespace

TEST(Turtle, TurnsPitchesAndRollsAsDocumented) {
    // H = +Y, L = −X, U = +Z: "+" turns H towards L.
    expectNear(endOf({{"F", {1}}, {"+", {90}}, {"F", {1}}}), {-1, 1, 0});
    expectNear(endOf({{"F", {1}}, {"-", {90}}, {"F", {1}}}), {1, 1, 0});
    // "&" pitches H down, towards −U.
    expectNear(endOf({{"F", {1}}, {"&", {90}}, {"F", {1}}}), {0, 1, -1});
    expectNear(endOf({{"F", {1}}, {"^", {90}}, {"F", {1}}}), {0, 1, 1});
    // "\" rolls L towards U, so a following "+" turns towards +Z.
    expectNear(endOf({{"F", {1}}, {"\\", {90}}, {"+", {90}}, {"F", {1}}}), {0, 1, 1});
    expectNear(endOf({{"F", {1}}, {"/", {90}}, {"+", {90}}, {"F", {1}}}), {0, 1, -1});
    // "|" turns back.
    expectNear(endOf({{"F", {1}}, {"|", {}}, {"F", {1}}}), {0, 0, 0});
    // 30° default angle and 1 m default step; f moves without drawing.
    const TreeModel t = interpretTree({{"f", {}}, {"+", {}}, {"F", {}}}, {});
    ASSERT_EQ(t.segments.size(), 1u);
    expectNear(t.segments[0].base, {0, 1, 0});
    expectNear(t.segments[0].top(), {-0.5, 1 + std::sqrt(3.0) / 2, 0});
}

TEST(Turtle, ManyRotationsKeepTheFrameOrthonormal) {
    // 360 turns of 1° give the start heading back; 1000 mixed rotations keep |H| = 1.
    ModuleString s;
    for (int i = 0; i < 360; ++i) s.push_back({"+", {1}});
    s.push_back({"F", {1}});
    expectNear(endOf(s), {0, 1, 0}, 1e-9);
    ModuleString mixed;
    for (int i = 0; i < 1000; ++i) {
        mixed.push_back({"+", {7.3}});
        mixed.push_back({"&", {11.1}});
        mixed.push_back({"\\", {3.7}});
    }
    mixed.push_back({"F", {1}});
    EXPECT_NEAR(glm::length(interpretTree(mixed, {}).segments[0].axis), 1.0, 1e-12);
}

TEST(Turtle, BracketsRestoreState) {
    const TreeModel t = interpretTree(
        {{"F", {1}}, {"[", {}}, {"+", {90}}, {"F", {1}}, {"]", {}}, {"F", {1}}}, {});
    ASSERT_EQ(t.segments.size(), 3u);
    expectNear(t.segments[1].top(), {-1, 1, 0});
    expectNear(t.segments[2].base, {0, 1, 0});
    expectNear(t.segments[2].top(), {0, 2, 0});
    // The radius comes back too: the side branch tapers, the trunk continues from its own top.
    EXPECT_DOUBLE_EQ(t.segments[2].radiusBaseWorld, t.segments[0].radiusTopWorld);
}

TEST(Turtle, OrdersRadiiAndUnknownSymbols) {
    TurtleParams p; // trunk 0.15, order 1 0.03, order 2 0.01, taper 0.01 per metre, min 0.002
    const TreeModel t = interpretTree({{"A", {}},
                                       {"N", {10}},
                                       {"[", {}},
                                       {"+", {60}},
                                       {"M1", {2}},
                                       {"D1", {3, 4}},
                                       {"[", {}},
                                       {"M3", {0.5}},
                                       {"]", {}},
                                       {"F", {1}},
                                       {"]", {}},
                                       {"N", {1, 0.3}},
                                       {"B", {}}},
                                      p);
    ASSERT_EQ(t.segments.size(), 5u);
    const auto& s = t.segments;
    EXPECT_EQ(s[0].order, 0);
    EXPECT_DOUBLE_EQ(s[0].radiusBaseWorld, 0.15);
    EXPECT_NEAR(s[0].radiusTopWorld, 0.05, 1e-12);
    EXPECT_EQ(s[1].order, 1); // M1 starts at min(0.05, 0.03)
    EXPECT_DOUBLE_EQ(s[1].radiusBaseWorld, 0.03);
    EXPECT_NEAR(s[1].radiusTopWorld, 0.01, 1e-12);
    EXPECT_EQ(s[2].order, 2); // M3 starts at min(0.01, 0.01), tapers to 0.005
    EXPECT_NEAR(s[2].radiusBaseWorld, 0.01, 1e-12);
    EXPECT_NEAR(s[2].radiusTopWorld, 0.005, 1e-12);
    EXPECT_EQ(s[3].order, 1); // F continues the order-1 axis, from its top radius
    EXPECT_NEAR(s[3].radiusBaseWorld, 0.01, 1e-12);
    EXPECT_NEAR(s[3].radiusTopWorld, 0.002, 1e-12); // clamped at minRadiusWorld
    EXPECT_EQ(s[4].order, 0);                        // explicit radius
    EXPECT_DOUBLE_EQ(s[4].radiusBaseWorld, 0.3);
}

TEST(Turtle, WidthSetsTheNextRadius) {
    const TreeModel t =
        interpretTree({{"N", {1}}, {"!", {0.2}}, {"M2", {1}}, {"M4", {1}}}, {});
    ASSERT_EQ(t.segments.size(), 3u);
    EXPECT_DOUBLE_EQ(t.segments[1].radiusBaseWorld, 0.1); // width is a diameter
    EXPECT_EQ(t.segments[1].order, 1);
    EXPECT_DOUBLE_EQ(t.segments[2].radiusBaseWorld, 0.01); // min(0.09, order-2 start 0.01)
}

TEST(Turtle, TwigsFollowTheHeading) {
    const TreeModel t = interpretTree(
        {{"N", {2}}, {"[", {}}, {"+", {90}}, {"M1", {1}}, {"L1", {8}}, {"F", {1}}, {"]", {}},
         {"L2", {}}},
        {});
    ASSERT_EQ(t.twigs.size(), 2u);
    const TwigPlacement& w = t.twigs[0];
    expectNear(w.base, {-1, 2, 0});
    expectNear(w.axis, {-1, 0, 0});
    EXPECT_NEAR(glm::dot(w.axis, w.reference), 0, 1e-12);
    EXPECT_NEAR(glm::length(w.reference), 1, 1e-12);
    EXPECT_EQ(w.coneCount, 8);
    // The turtle moved to the twig's end: the F after it starts 8·dh further.
    expectNear(t.segments[2].base, {-1 - 8 * t.cone.coneSpacingWorld, 2, 0});
    EXPECT_EQ(t.twigs[1].coneCount, 8); // default cones per twig
    expectNear(t.twigs[1].base, {0, 2, 0});
}

TEST(Turtle, BoundsContainEveryNeedleAndSegment) {
    ModuleString s{{"N", {5}}};
    for (int i = 0; i < 12; ++i) {
        s.push_back({"[", {}});
        s.push_back({"\\", {137.5 * i}});
        s.push_back({"&", {70}});
        s.push_back({"M1", {1.5}});
        s.push_back({"L1", {6}});
        s.push_back({"]", {}});
        s.push_back({"N", {0.3}});
    }
    const TreeModel t = interpretTree(s, {});
    const auto inside = [&](const glm::dvec3& p) {
        for (int a = 0; a < 3; ++a) {
            EXPECT_GE(p[a], t.bounds.min[a] - 1e-12);
            EXPECT_LE(p[a], t.bounds.max[a] + 1e-12);
        }
        EXPECT_LE(glm::length(p - t.sphereCentre), t.sphereRadiusWorld + 1e-12);
    };
    std::size_t needleCount = 0;
    for (const TwigPlacement& w : t.twigs)
        for (const Needle& n : twigNeedles(t.cone, w)) {
            inside(n.base);
            inside(n.tip());
            ++needleCount;
        }
    for (const BranchSegment& b : t.segments) {
        inside(b.base);
        inside(b.top());
    }
    EXPECT_EQ(needleCount, 12u * 6u * 16u);
    // Not absurdly loose: the sphere is within 2× the half-diagonal of the box.
    EXPECT_LE(t.sphereRadiusWorld, glm::length(t.bounds.max - t.bounds.min));
}

TEST(Turtle, BadModulesAreInputErrors) {
    const auto expectError = [](const ModuleString& s, const std::string& where) {
        try {
            TurtleParams p;
            p.sourceName = "pine.lsys";
            interpretTree(s, p);
            ADD_FAILURE() << "no error, expected one at " << where;
        } catch (const InputError& e) {
            EXPECT_EQ(e.where(), where) << e.what();
        }
    };
    expectError({{"F", {1}}, {"F", {-1}}}, "pine.lsys: module 1 'F'");
    expectError({{"F", {std::nan("")}}}, "pine.lsys: module 0 'F'");
    expectError({{"+", {INFINITY}}}, "pine.lsys: module 0 '+'");
    expectError({{"N", {1, 0}}}, "pine.lsys: module 0 'N'");
    expectError({{"F", {1, 2}}}, "pine.lsys: module 0 'F'");
    expectError({{"L1", {2.5}}}, "pine.lsys: module 0 'L1'");
    expectError({{"L2", {0}}}, "pine.lsys: module 0 'L2'");
    expectError({{"!", {}}}, "pine.lsys: module 0 '!'");
    expectError({{"F", {1}}, {"]", {}}}, "pine.lsys: module 1 ']'");
    expectError({{"[", {}}, {"F", {1}}}, "pine.lsys");
}

TEST(Turtle, LimitsAreCheckedBeforeWork) {
    TurtleParams p;
    p.limits.maxNeedlesPerTree = 1'000'000;
    // 1000 twigs of 10000 cones of 16 needles = 1.6e8 needles: refused at once.
    ModuleString s;
    for (int i = 0; i < 1000; ++i) s.push_back({"L1", {10000}});
    const auto start = std::chrono::steady_clock::now();
    try {
        interpretTree(s, p);
        ADD_FAILURE() << "no error";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("160000000 needles"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("1000000"), std::string::npos) << e.what();
    }
    EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 0.5);
    p.limits.maxTwigsPerTree = 999;
    EXPECT_THROW(interpretTree(s, p), InputError);
    TurtleParams q;
    q.limits.maxBranchDepth = 10;
    ModuleString deep(11, Module{"[", {}});
    EXPECT_THROW(interpretTree(deep, q), InputError);
    q.needles.needlesPerCone = 0;
    try {
        interpretTree({}, q);
        ADD_FAILURE();
    } catch (const InputError& e) {
        EXPECT_EQ(e.where(), "tree: needles.needlesPerCone");
    }
}

// L1(n, N, len), the form of assets/grammars: n cones spread over len, the turtle in place.
TEST(Turtle, SpreadTwigFormOfThePineGrammars) {
    const TreeModel t = interpretTree(
        {{"N", {1}}, {"L1", {8, 16, 2.0}}, {"M1", {2}}, {"L2", {4, 16}}}, {});
    ASSERT_EQ(t.twigs.size(), 2u);
    const TwigPlacement& w = t.twigs[0];
    expectNear(w.base, {0, 1, 0});
    EXPECT_DOUBLE_EQ(w.coneSpacingWorld, 0.25);
    EXPECT_DOUBLE_EQ(twigConeSpacingWorld(t.cone, w), 0.25);
    expectNear(t.segments[1].base, {0, 1, 0}); // did not move
    const auto needles = twigNeedles(t.cone, w);
    ASSERT_EQ(needles.size(), 8u * 16u);
    EXPECT_NEAR(needles.front().base.y, 1 + 0.125, 1e-12);
    EXPECT_NEAR(needles.back().base.y, 1 + 2 - 0.125, 1e-12);
    // L2(4, 16): dense twig at dh, and the turtle moved past it.
    EXPECT_DOUBLE_EQ(twigConeSpacingWorld(t.cone, t.twigs[1]), t.cone.coneSpacingWorld);
    TurtleParams p;
    p.needles.needlesPerCone = 20;
    EXPECT_THROW(interpretTree({{"L1", {8, 16, 2.0}}}, p), InputError);
    EXPECT_THROW(interpretTree({{"L1", {8, 16, 0.0}}}, {}), InputError);
    EXPECT_THROW(interpretTree({{"L1", {8, 16, 1.0, 2.0}}}, {}), InputError);
}

// ABOP p. 57: `$` rolls about H until L is horizontal (L = V x H / |V x H|, V = +Y).
TEST(Turtle, RollToHorizontalLevelsTheLeftVector) {
    // Pitch down 60°, roll 40° (L tilts out of the horizontal), then $ and a 90° turn: the
    // turn is about U, in the plane of H and L, so with L horizontal the new heading is
    // horizontal, whatever the roll was.
    for (double roll : {0.0, 40.0, -75.0, 130.0}) {
        const TreeModel t = interpretTree({{"&", {60}}, {"/", {roll}}, {"$", {}}, {"+", {90}},
                                           {"F", {1}}},
                                          {});
        ASSERT_EQ(t.segments.size(), 1u);
        EXPECT_NEAR(t.segments[0].axis.y, 0.0, 1e-12) << "roll " << roll;
        // Without $ the same turn leaves the horizontal (except for roll 0).
        const TreeModel u = interpretTree({{"&", {60}}, {"/", {roll}}, {"+", {90}}, {"F", {1}}}, {});
        if (roll != 0.0) {
            EXPECT_GT(std::abs(u.segments[0].axis.y), 0.1) << "roll " << roll;
        }
    }
    // $ does not move the heading: H stays, L ⟂ H and horizontal, U = H x L.
    const TreeModel h = interpretTree({{"&", {30}}, {"\\", {25}}, {"$", {}}, {"F", {1}}}, {});
    expectNear(h.segments[0].axis, {0, std::cos(std::numbers::pi / 6), -std::sin(std::numbers::pi / 6)});
    // With H vertical, L is already horizontal: the frame is kept (no NaN).
    expectNear(endOf({{"$", {}}, {"+", {90}}, {"F", {1}}}), {-1, 0, 0});
}

// `%` cuts the rest of its branch: nothing after it up to the branch's ']' is drawn or
// counted against the limits; outside any branch it ends the tree.
TEST(Turtle, CutSkipsTheRestOfTheBranch) {
    const TreeModel t = interpretTree({{"F", {1}}, {"[", {}}, {"+", {90}}, {"F", {0.5}}, {"%", {}},
                                       {"F", {7}}, {"[", {}}, {"L1", {4}}, {"]", {}}, {"]", {}},
                                       {"F", {2}}},
                                      {});
    ASSERT_EQ(t.segments.size(), 3u);
    EXPECT_TRUE(t.twigs.empty());
    expectNear(t.segments[1].top(), {-0.5, 1, 0});
    expectNear(t.segments[2].top(), {0, 3, 0}); // the state after ']' is the one before '['
    const TreeModel end = interpretTree({{"F", {1}}, {"%", {}}, {"F", {1}}}, {});
    EXPECT_EQ(end.segments.size(), 1u);
    // What is cut is not counted: a cut twig over the cone limit is no error.
    TurtleParams p;
    p.limits.maxConesPerTwig = 10;
    EXPECT_NO_THROW(interpretTree({{"[", {}}, {"%", {}}, {"L1", {1000}}, {"]", {}}}, p));
    EXPECT_THROW(interpretTree({{"[", {}}, {"L1", {1000}}, {"]", {}}}, p), InputError);
    // Strict: neither takes a parameter.
    EXPECT_THROW(interpretTree({{"%", {1}}}, {}), InputError);
    EXPECT_THROW(interpretTree({{"$", {1}}}, {}), InputError);
}
