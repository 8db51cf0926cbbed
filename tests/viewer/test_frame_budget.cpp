// The viewer's frame budget (viewer::FrameBudget) against synthetic frame costs: it settles
// within the budget when the budget is reachable, gives quality back when the frame gets
// cheaper, never goes below its floor or above 1, leaves the scale at 1 without a budget, and
// does not give quality away where a coarser scale is not cheaper; its second lever, the
// crowns' resolution, only once the limits stop paying, and given back first.
#include "viewer/frame_budget.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>

using conifer::viewer::FrameBudget;

namespace {
// Runs `frames` frames of cost(scale) (with a deterministic +-10 % jitter, like a loaded machine)
// and returns the cost at the final scale.
double run(FrameBudget& b, const std::function<double(double)>& cost, int frames) {
    for (int i = 0; i < frames; ++i) b.update(cost(b.scale()) * (1.0 + 0.1 * std::sin(1.7 * i)));
    return cost(b.scale());
}
} // namespace

TEST(FrameBudget, NoBudgetKeepsFullQuality) {
    FrameBudget b;
    EXPECT_FALSE(b.active());
    for (int i = 0; i < 50; ++i) EXPECT_EQ(b.update(1000), 1.0);
}

TEST(FrameBudget, SettlesWithinAReachableBudget) {
    // Cost falls with the square of the scale (level-2 trees' screen area ~ distance^-2) over a
    // fixed part (terrain, wood): 400 ms at full quality, 30 ms at scale 0.
    const auto cost = [](double s) { return 30 + 370 * s * s; };
    FrameBudget b(100);
    const double settled = run(b, cost, 300);
    EXPECT_LE(settled, 100.0 * 1.1) << "scale " << b.scale();
    EXPECT_GE(settled, 100.0 * FrameBudget::kHeadroom * 0.8) << "gave up more quality than needed: scale " << b.scale();
    EXPECT_TRUE(b.settled());
    EXPECT_LT(b.scale(), 1.0);
    // The scene gets cheaper (the user looks at the sky): quality comes back, up to 1.
    const double cheap = run(b, [](double s) { return 10 + 20 * s; }, 300);
    EXPECT_EQ(b.scale(), 1.0);
    EXPECT_LT(cheap, 100.0);
}

TEST(FrameBudget, StopsAtItsFloorWhenTheBudgetIsOutOfReach) {
    FrameBudget b(50, 0.1);
    // Never below 80 ms: the scale falls until a step saves under kMinGain (0.125 -> 0.1 saves
    // 2.7 %), then stays at or just above its floor.
    run(b, [](double s) { return 80 + 100 * s; }, 140);
    EXPECT_GE(b.scale(), 0.1);
    EXPECT_LE(b.scale(), 0.2);
    b.setBudget(0); // turned off: full quality again
    EXPECT_EQ(b.scale(), 1.0);
    EXPECT_EQ(b.update(1e6), 1.0);
}

TEST(FrameBudget, IgnoresMissingMeasurements) {
    FrameBudget b(100);
    for (int i = 0; i < 20; ++i) b.update(std::nan(""));
    EXPECT_EQ(b.scale(), 1.0);
    for (int i = 0; i < 20; ++i) b.update(-1);
    EXPECT_EQ(b.scale(), 1.0);
}

TEST(FrameBudget, KeepsQualityWhenCoarserIsNotCheaper) {
    // As on llvmpipe with level 3 nearer than its twigs' pixel (docs/lod.md): the frame gets
    // slower as the scale falls. The budget tries one step, sees no gain, and stays at 1.
    FrameBudget b(100);
    int below = 0;
    for (int i = 0; i < 140; ++i) {
        b.update(300 + 100 * (1 - b.scale()));
        if (b.scale() < 1) ++below;
    }
    EXPECT_EQ(b.scale(), 1.0);
    EXPECT_LE(below, 2 * FrameBudget::kFramesPerStep) << "more than one trial step";
    EXPECT_TRUE(b.settled());
}

TEST(FrameBudget, IgnoresTheWarmUpFrames) {
    // The first frames build the LOD programs and tables (seconds on llvmpipe): a budget that
    // read them would step down for nothing.
    FrameBudget b(100);
    for (int i = 0; i < FrameBudget::kWarmupFrames; ++i) b.update(5000);
    for (int i = 0; i < 50; ++i) b.update(80);
    EXPECT_EQ(b.scale(), 1.0);
}

// The second lever, level 4's crowns' resolution (FrameBudget::crownResolution): used only once
// the limits stop paying, given back before them.
namespace {
// cost(scale, resolution); atFloor(scale): no tree a lower scale could move (all at level 4).
struct TwoLevers {
    std::function<double(double, double)> cost;
    std::function<bool(double)> atFloor;
    bool crowns = true; // the frame draws level-4 crowns
};
// Runs `frames` frames; `seen(b)` after each update. Returns the cost at the final levers.
// jitter: the +-fraction of run()'s deterministic noise above.
double run(FrameBudget& b, const TwoLevers& f, int frames, const std::function<void(const FrameBudget&)>& seen = {},
           double jitter = 0.1) {
    for (int i = 0; i < frames; ++i) {
        const double s = b.scale(), r = b.crownResolution();
        b.update(f.cost(s, r) * (1.0 + jitter * std::sin(1.7 * i)), f.atFloor(s), f.crowns);
        if (seen) seen(b);
    }
    return f.cost(b.scale(), b.crownResolution());
}
} // namespace

TEST(FrameBudget, LowersTheCrownsResolutionWhenEveryTreeIsAtLevel4) {
    // The default forest: every tree at level 4 at any scale, the frame mostly the crowns'
    // layer (its cost as its pixels, the square of the resolution) over 20 ms of terrain.
    const TwoLevers forest{[](double, double r) { return 20 + 500 * r * r; }, [](double) { return true; }};
    FrameBudget b(100);
    const double settled = run(b, forest, 300);
    EXPECT_EQ(b.scale(), 1.0) << "the limits move no tree: left alone";
    EXPECT_DOUBLE_EQ(b.crownResolution(), 1.0 / 3.0); // 76 ms; 1/2 is 145 ms
    EXPECT_LE(settled, 100.0);
    EXPECT_TRUE(b.settled());
    // Out of reach even at the last rung (1/16: 22 ms, each rung down saving over kMinGain):
    // it stays there, the scale still 1.
    FrameBudget tight(20);
    run(tight, forest, 300);
    EXPECT_DOUBLE_EQ(tight.crownResolution(), FrameBudget::kCrownResolutions.back());
    EXPECT_EQ(tight.scale(), 1.0);
}

TEST(FrameBudget, LimitsFirstThenTheCrownsThenBackInReverse) {
    // Lower scales pay down to 0.3 (every tree at level 4 below it); the crowns' layer costs too.
    const TwoLevers scene{[](double s, double r) { return 30 + 300 * s * s + 400 * r * r; },
                          [](double s) { return s <= 0.3; }};
    FrameBudget b(120);
    bool crownsBeforeLimitsStopped = false;
    run(b, scene, 400, [&](const FrameBudget& x) {
        if (x.crownResolution() < 1 && x.scale() > 0.3) crownsBeforeLimitsStopped = true;
    });
    EXPECT_FALSE(crownsBeforeLimitsStopped) << "the resolution fell while the limits still paid";
    EXPECT_LE(b.scale(), 0.3);
    EXPECT_LT(b.crownResolution(), 1.0);
    EXPECT_LE(scene.cost(b.scale(), b.crownResolution()), 120.0 * 1.1);
    EXPECT_TRUE(b.settled());
    // Cheap again (the user looks at the sky): the resolution comes back to 1 before the scale rises.
    const TwoLevers sky{[](double s, double r) { return 10 + 10 * s + 20 * r * r; }, [](double s) { return s <= 0.3; }};
    const double lowScale = b.scale();
    bool scaleRoseFirst = false;
    run(b, sky, 400, [&](const FrameBudget& x) {
        if (x.scale() > lowScale && x.crownResolution() < 1) scaleRoseFirst = true;
    });
    EXPECT_FALSE(scaleRoseFirst) << "the limits came back before the crowns' resolution";
    EXPECT_EQ(b.crownResolution(), 1.0);
    EXPECT_EQ(b.scale(), 1.0);
}

TEST(FrameBudget, KeepsTheCrownsWhereALowerResolutionIsNotCheaper) {
    // A frame without level 4 (a forced level 2): the crowns' resolution is no lever, never tried.
    FrameBudget none(100);
    const TwoLevers level2{[](double, double) { return 300.0; }, [](double) { return true; }, false};
    run(none, level2, 300, [](const FrameBudget& x) { EXPECT_EQ(x.crownResolution(), 1.0); }, 0.0);
    EXPECT_TRUE(none.settled());
    // Crowns whose resolution does not change the frame (its cost all per tree): a trial rung,
    // no gain, back to full resolution until the retry (kRungRetryFrames), one trial per retry.
    // Without noise, as KeepsQualityWhenCoarserIsNotCheaper: a 5-frame median that moves by
    // 5 % reads as a gain.
    const TwoLevers perTree{[](double, double) { return 300.0; }, [](double) { return true; }, true};
    FrameBudget b(100);
    int below = 0;
    constexpr int kFrames = 140;
    run(b, perTree, kFrames, [&](const FrameBudget& x) { below += x.crownResolution() < 1; }, 0.0);
    EXPECT_EQ(b.scale(), 1.0);
    // Each trial: kFramesPerStep frames a rung down, then at least kRungRetryFrames at 1.
    const int trials = kFrames / (FrameBudget::kRungRetryFrames + 2 * FrameBudget::kFramesPerStep) + 1;
    EXPECT_LE(below, trials * FrameBudget::kFramesPerStep) << "more than one trial rung per retry";
    EXPECT_GE(kFrames - below, kFrames * 3 / 4) << "full resolution most of the time";
    b.setBudget(0); // off: full quality
    EXPECT_EQ(b.crownResolution(), 1.0);
}
