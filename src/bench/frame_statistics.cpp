#include "bench/frame_statistics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace conifer::bench {

double percentile(std::vector<double> samples, double p) {
    if (samples.empty()) return std::numeric_limits<double>::quiet_NaN();
    std::sort(samples.begin(), samples.end());
    const double h = (static_cast<double>(samples.size()) - 1.0) * std::clamp(p, 0.0, 100.0) / 100.0;
    const auto lo = static_cast<std::size_t>(std::floor(h));
    const std::size_t hi = std::min(lo + 1, samples.size() - 1);
    return samples[lo] + (h - static_cast<double>(lo)) * (samples[hi] - samples[lo]);
}

std::vector<std::size_t> paretoFront(const std::vector<CostErrorPoint>& points) {
    std::vector<std::size_t> order(points.size());
    std::iota(order.begin(), order.end(), std::size_t{0});
    // By cost, then error, then index: a sweep keeps each point whose error is below every
    // error seen at lower or equal cost.
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
        if (points[a].costMs != points[b].costMs) return points[a].costMs < points[b].costMs;
        return points[a].error < points[b].error;
    });
    std::vector<std::size_t> front;
    double bestError = std::numeric_limits<double>::infinity();
    for (std::size_t i : order) {
        if (points[i].error < bestError) {
            front.push_back(i);
            bestError = points[i].error;
        }
    }
    return front;
}

} // namespace conifer::bench
