#include "viewer/frame_time_history.hpp"

#include <algorithm>
#include <cmath>

namespace conifer::viewer {

FrameTimeHistory::FrameTimeHistory(std::size_t capacity) : values_(std::max<std::size_t>(capacity, 1)) {}

void FrameTimeHistory::push(float ms) {
    if (!(ms >= 0)) return;
    values_[next_] = ms;
    next_ = (next_ + 1) % values_.size();
    count_ = std::min(count_ + 1, values_.size());
}

std::vector<float> FrameTimeHistory::ordered() const {
    std::vector<float> out;
    out.reserve(count_);
    const std::size_t first = (next_ + values_.size() - count_) % values_.size();
    for (std::size_t i = 0; i < count_; ++i) out.push_back(values_[(first + i) % values_.size()]);
    return out;
}

float FrameTimeHistory::percentile(double p) const {
    if (count_ == 0) return 0;
    std::vector<float> v = ordered();
    std::sort(v.begin(), v.end());
    const double rank = std::ceil(std::clamp(p, 0.0, 100.0) / 100.0 * static_cast<double>(v.size()));
    const std::size_t index = rank < 1 ? 0 : static_cast<std::size_t>(rank) - 1;
    return v[std::min(index, v.size() - 1)];
}

} // namespace conifer::viewer
