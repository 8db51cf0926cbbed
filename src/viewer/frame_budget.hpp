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
//
// A second lever below the limits: level 4's crowns drawn at a reduced resolution (the tree
// layer, FrameRenderer::setCrownResolution), a rung of kCrownResolutions. It is used where the
// frame draws level-4 crowns, once the limits stop paying: every tree already at level 4 (update's `limitsAtFloor`: a lower scale
// changes no tree), or the scale at its floor (minScale or a refused step). Quality comes back
// in the reverse order: the crowns' resolution first, then the limits. A rung up is taken only
// where the frame scaled by the layer's pixel ratio, an upper bound of its cost there, fits
// the budget (so it does not step back down at once); a rung down that saved under kMinGain is
// undone and refused for kRungRetryFrames frames, fewer than a scale step's kRetryFrames: a
// lower resolution is never dearer where level 4 is drawn, so a refusal is mostly the noise of
// a loaded machine (5-frame medians moving by 10-20 % there).
#include <array>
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
    // The time of the frame just drawn at scale() and crownResolution(); `limitsAtFloor`:
    // that frame had no tree a lower scale could move (all at level 4); `crownsInFrame`: it
    // drew level-4 crowns (without, the crowns' resolution is not a lever). Returns the scale
    // for the next frame (crownResolution() its resolution).
    double update(double frameMs, bool limitsAtFloor = false, bool crownsInFrame = false);
    double scale() const { return scale_; }
    // Level 4's crowns' resolution for the next frame, a fraction of the frame's per axis.
    double crownResolution() const { return kCrownResolutions[static_cast<std::size_t>(rung_)]; }
    // True when the last kSettleFrames updates left the scale unchanged.
    bool settled() const { return unchanged_ >= kSettleFrames; }

    static constexpr int kWarmupFrames = 5;   // ignored after start or a new budget (shader builds)
    static constexpr int kFramesPerStep = 5;  // frames measured at one scale before deciding
    static constexpr int kSettleFrames = 15;  // unchanged updates after which it is settled
    static constexpr double kHeadroom = 0.7;  // below headroom * budget the scale rises
    static constexpr double kMinGain = 0.05;  // a step down must save this fraction of the frame
    static constexpr int kRetryFrames = 150;  // after which a refused step down is tried again
    static constexpr int kRungRetryFrames = 30; // the same for a refused rung of the crowns' resolution
    // The crowns' resolutions, full first (per axis: the layer's pixels fall as its square),
    // down to scene::kMinCrownResolution, 1/16. Below 1/8 most of the default forest's crowns
    // are below the layer's marched size and draw their integrated coverage (headless 960x540,
    // quiet machine: 99.9 / 83.3 / 63.0 ms at 1/8, 1/12, 1/16, README "Interactive frames").
    static constexpr std::array<double, 9> kCrownResolutions = {1.0,  0.75,  0.5,        1.0 / 3.0, 0.25,
                                                                1.0 / 6.0, 0.125, 1.0 / 12.0, 0.0625};

private:
    double budgetMs_ = 0, minScale_ = 0.05, scale_ = 1;
    std::vector<double> window_;
    int unchanged_ = 0;
    int warmup_ = kWarmupFrames;
    double floor_ = 0;           // no step below this (a step down that did not pay)
    int framesSinceFloor_ = 0, framesSinceRungRefused_ = 0;
    double lastMedian_ = -1, lastScale_ = 1; // the step before this one
    int rung_ = 0, lastRung_ = 0;            // index into kCrownResolutions, now and before
    int rungCeiling_ = static_cast<int>(kCrownResolutions.size()) - 1; // no rung beyond (refused)
};

} // namespace conifer::viewer
