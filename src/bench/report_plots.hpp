#pragma once
// The bench's plots, drawn with bench/plot.hpp and written as PNG, without GL:
//   time_vs_error.png (and time_vs_error_<scenario>.png for each scenario with two or more
//   policies): frame time median (x, log) against RMSE to the reference (y, log), one
//   marker per policy, the Pareto front (bench/frame_statistics.hpp) as a grey line;
//   time_vs_trees.png: frame time median against tree count (both log), one line per policy,
//   over the §5.2 scenes and the large forests.
#include "bench/plot.hpp"
#include "bench/results.hpp"

#include <filesystem>
#include <string>
#include <vector>

namespace conifer::bench {

PlotSpec timeVsErrorPlot(const std::vector<Record>& records, const std::string& scenario);
PlotSpec timeVsTreesPlot(const std::vector<Record>& records);

// "5.2 36 trees" -> "5_2_36_trees".
std::string fileSlug(const std::string& name);

// Writes the plots into `dir` (created); returns the files written.
std::vector<std::filesystem::path> writeBenchPlots(const std::filesystem::path& dir,
                                                   const std::vector<Record>& records);

} // namespace conifer::bench
