#pragma once
// The last N frame times (ring buffer) and their percentiles, for the viewer's statistics.
#include <cstddef>
#include <vector>

namespace conifer::viewer {

class FrameTimeHistory {
public:
    explicit FrameTimeHistory(std::size_t capacity = 300);
    void push(float milliseconds); // negative (unavailable) values are not recorded
    std::size_t size() const { return count_; }
    std::size_t capacity() const { return values_.size(); }
    // Oldest first.
    std::vector<float> ordered() const;
    // Nearest-rank percentile, p in (0, 100]: the smallest value with at least p % of the
    // values at or below it. 0 when empty.
    float percentile(double p) const;

private:
    std::vector<float> values_;
    std::size_t next_ = 0, count_ = 0;
};

} // namespace conifer::viewer
