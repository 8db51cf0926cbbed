#pragma once
// A frame budget for the viewer: the factor by which the LOD limits are scaled (1 = the
// renderer's own limits, full quality; smaller = each level used nearer the eye, i.e. coarser
// levels sooner) so that the frame time fits `budgetMs`. Pure logic, fed one measured frame
// time per frame, tested without a window (tests/viewer/test_frame_budget.cpp).
//
// The controller waits for a few frames at each scale (a frame time is noisy, and one frame
// after a change still shows the old scale's cost), takes their median, and then:
//   median > budget          -> scale *= clamp(budget / median, 0.5, 0.9)   (cost falls with the scale)
//   median < headroom budget -> scale *= min(1.25, ...), never above 1     (give quality back)
// with a dead band in between, so it settles instead of oscillating. A step down that did not
// make the frame at least kMinGain cheaper is undone and the scale kept from going below it
// for kRetryFrames frames: on llvmpipe coarser levels are not always cheaper (level 3's
// per-vertex twig light is serial vertex work, docs/lod.md), and the budget must then keep the
// quality rather than give it away for nothing.
#include <cstddef>
#include <vector>

namespace conifer::viewer {

class FrameBudget {
public:
    // budgetMs <= 0: no budget (scale stays 1). minScale in (0, 1].
    explicit FrameBudget(double budgetMs = 0, double minScale = 0.05);
    void setBudget(double budgetMs); // keeps the scale; 0 turns the budget off (scale 1)
    double budgetMs() const { return budgetMs_; }
    bool active() const { return budgetMs_ > 0; }
    // The time of the frame just drawn at scale(); returns the scale for the next frame.
    double update(double frameMs);
    double scale() const { return scale_; }
    // True when the last kSettleFrames updates left the scale unchanged.
    bool settled() const { return unchanged_ >= kSettleFrames; }

    static constexpr int kWarmupFrames = 5;   // ignored after start or a new budget (shader builds)
    static constexpr int kFramesPerStep = 5;  // frames measured at one scale before deciding
    static constexpr int kSettleFrames = 15;  // unchanged updates after which it is settled
    static constexpr double kHeadroom = 0.7;  // below headroom * budget the scale rises
    static constexpr double kMinGain = 0.05;  // a step down must save this fraction of the frame
    static constexpr int kRetryFrames = 150;  // after which a refused step down is tried again

private:
    double budgetMs_ = 0, minScale_ = 0.05, scale_ = 1;
    std::vector<double> window_;
    int unchanged_ = 0;
    int warmup_ = kWarmupFrames;
    double floor_ = 0;           // no step below this (a step down that did not pay)
    int framesSinceFloor_ = 0;
    double lastMedian_ = -1, lastScale_ = 1; // the step before this one
};

} // namespace conifer::viewer
