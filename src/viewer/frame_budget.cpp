#include "viewer/frame_budget.hpp"

#include <algorithm>

namespace conifer::viewer {

FrameBudget::FrameBudget(double budgetMs, double minScale)
    : budgetMs_(std::max(budgetMs, 0.0)), minScale_(std::clamp(minScale, 1e-3, 1.0)) {}

void FrameBudget::setBudget(double budgetMs) {
    budgetMs_ = std::max(budgetMs, 0.0);
    if (budgetMs_ == 0) scale_ = 1;
    window_.clear();
    unchanged_ = 0;
    floor_ = 0;
    lastMedian_ = -1;
    warmup_ = kWarmupFrames;
}

double FrameBudget::update(double frameMs) {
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
    if (framesSinceFloor_ > kRetryFrames) floor_ = 0;
    // The previous step went down: did it pay? If not, back to where it came from, and no
    // lower than that for a while.
    if (lastMedian_ >= 0 && scale_ < lastScale_ && median > (1.0 - kMinGain) * lastMedian_) {
        floor_ = lastScale_;
        framesSinceFloor_ = 0;
        scale_ = lastScale_;
        lastMedian_ = -1;
        unchanged_ = 0;
        return scale_;
    }
    double next = scale_;
    if (median > budgetMs_) next = scale_ * std::clamp(budgetMs_ / median, 0.5, 0.9);
    else if (median < kHeadroom * budgetMs_) next = scale_ * std::min(1.25, kHeadroom * budgetMs_ / std::max(median, 1e-3));
    next = std::clamp(next, std::max(minScale_, floor_), 1.0);
    lastMedian_ = median;
    lastScale_ = scale_;
    if (next != scale_) unchanged_ = 0;
    else ++unchanged_;
    scale_ = next;
    return scale_;
}

} // namespace conifer::viewer
