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
// with a dead band in between, so it settles instead of oscillating. It assumes only that the
// cost does not rise when the scale falls.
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

    static constexpr int kFramesPerStep = 5;  // frames measured at one scale before deciding
    static constexpr int kSettleFrames = 15;  // unchanged updates after which it is settled
    static constexpr double kHeadroom = 0.7;  // below headroom * budget the scale rises

private:
    double budgetMs_ = 0, minScale_ = 0.05, scale_ = 1;
    std::vector<double> window_;
    int unchanged_ = 0;
};

} // namespace conifer::viewer
