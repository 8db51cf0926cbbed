// The viewer's frame budget (viewer::FrameBudget) against synthetic frame costs: it settles
// within the budget when the budget is reachable, gives quality back when the frame gets
// cheaper, never goes below its floor or above 1, leaves the scale at 1 without a budget, and
// does not give quality away where a coarser scale is not cheaper.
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
