#include "viewer/frame_budget.hpp"

#include <algorithm>

namespace conifer::viewer {

FrameBudget::FrameBudget(double budgetMs, double minScale)
    : budgetMs_(std::max(budgetMs, 0.0)), minScale_(std::clamp(minScale, 1e-3, 1.0)) {}

void FrameBudget::setBudget(double budgetMs) {
    budgetMs_ = std::max(budgetMs, 0.0);
    if (budgetMs_ == 0) scale_ = 1, rung_ = 0;
    rungCeiling_ = static_cast<int>(kCrownResolutions.size()) - 1;
    window_.clear();
    unchanged_ = 0;
    floor_ = 0;
    lastMedian_ = -1;
    warmup_ = kWarmupFrames;
}

double FrameBudget::update(double frameMs, bool limitsAtFloor, bool crownsInFrame) {
    if (!active() || !(frameMs >= 0)) return scale_; // no budget, or no measurement (NaN)
    if (warmup_ > 0) { // the first frames build shaders and tables: not the scene's cost
        --warmup_;
        return scale_;
    }
    window_.push_back(frameMs);
    if (static_cast<int>(window_.size()) < kFramesPerStep) {
        ++unchanged_;
        return scale_;
    }
    std::vector<double> sorted = window_;
    std::nth_element(sorted.begin(), sorted.begin() + kFramesPerStep / 2, sorted.end());
    const double median = sorted[kFramesPerStep / 2];
    window_.clear();
    framesSinceFloor_ += kFramesPerStep;
    framesSinceRungRefused_ += kFramesPerStep;
    if (framesSinceFloor_ > kRetryFrames) floor_ = 0;
    if (framesSinceRungRefused_ > kRungRetryFrames) rungCeiling_ = static_cast<int>(kCrownResolutions.size()) - 1;
    // The previous step went down (either lever): did it pay? If not, back to where it came
    // from, and no lower than that for a while.
    const bool scaleDown = scale_ < lastScale_, rungDown = rung_ > lastRung_;
    if (lastMedian_ >= 0 && (scaleDown || rungDown) && median > (1.0 - kMinGain) * lastMedian_) {
        if (scaleDown) floor_ = lastScale_, framesSinceFloor_ = 0;
        if (rungDown) rungCeiling_ = lastRung_, framesSinceRungRefused_ = 0;
        scale_ = lastScale_;
        rung_ = lastRung_;
        lastMedian_ = -1;
        unchanged_ = 0;
        return scale_;
    }
    double next = scale_;
    int nextRung = rung_;
    const double scaleFloor = std::max(minScale_, floor_);
    if (median > budgetMs_) {
        // The limits first, while a lower scale can move a tree; then the crowns' resolution.
        if (!limitsAtFloor && scale_ > scaleFloor) next = scale_ * std::clamp(budgetMs_ / median, 0.5, 0.9);
        else if (crownsInFrame && rung_ < rungCeiling_) ++nextRung;
    } else if (median < kHeadroom * budgetMs_) {
        // Quality back in the reverse order: the crowns' resolution, then the limits.
        if (rung_ > 0) {
            const double ratio = kCrownResolutions[static_cast<std::size_t>(rung_ - 1)] /
                                 kCrownResolutions[static_cast<std::size_t>(rung_)];
            if (median * ratio * ratio <= budgetMs_) --nextRung;
        } else {
            next = scale_ * std::min(1.25, kHeadroom * budgetMs_ / std::max(median, 1e-3));
        }
    }
    next = std::clamp(next, scaleFloor, 1.0);
    lastMedian_ = median;
    lastScale_ = scale_;
    lastRung_ = rung_;
    if (next != scale_ || nextRung != rung_) unchanged_ = 0;
    else ++unchanged_;
    scale_ = next;
    rung_ = nextRung;
    return scale_;
}

} // namespace conifer::viewer
