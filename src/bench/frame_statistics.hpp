#pragma once
// Summaries of per-frame measurements, without GL: median and 95th percentile of frame times,
// and the Pareto front of (time, error) points.
#include <cstddef>
#include <vector>

namespace conifer::bench {

// Percentile p in [0, 100] of `samples` by linear interpolation between closest ranks (the
// "R-7" / NumPy default definition): rank h = (n - 1) p / 100, value
// x[floor h] + (h - floor h)(x[floor h + 1] - x[floor h]) of the sorted samples.
// NaN for no samples. Non-finite samples are not expected (frame times are finite).
double percentile(std::vector<double> samples, double p);
inline double median(std::vector<double> samples) { return percentile(std::move(samples), 50.0); }

// A point of the time-against-error plane: lower time and lower error are both better.
struct CostErrorPoint {
    double costMs = 0;
    double error = 0; // e.g. RMSE; lower is better
};

// Indices of the non-dominated points (no other point is at most as costly and at most as
// wrong, and strictly better in one), sorted by increasing cost. Ties keep the first index.
std::vector<std::size_t> paretoFront(const std::vector<CostErrorPoint>& points);

} // namespace conifer::bench
