#pragma once
// The bench's plots: src/bench/bench_plots.py draws them with matplotlib from results.csv
// (time against the tree error per scenario, time against trees, flicker per policy) and
// lists them in plots.json. The measurements never need Python: only this step does, and it
// fails with the package to install (python3-matplotlib) when it cannot run.
#include <filesystem>
#include <string>
#include <vector>

namespace conifer::bench {

// The interpreter: $CONIFER_PYTHON, else /usr/bin/python3 (where Debian's python3-matplotlib
// installs), else "python3" on PATH.
std::string plotPython();
// The script: $CONIFER_BENCH_PLOT_SCRIPT, else src/bench/bench_plots.py of the source tree.
std::filesystem::path plotScript();

// Runs the script on `resultsCsv` into `dir` and returns the files it wrote (from its
// plots.json). Throws CheckFailed naming python3-matplotlib when Python or matplotlib is
// missing, or with the script's message when it fails.
std::vector<std::filesystem::path> writeBenchPlots(const std::filesystem::path& dir,
                                                   const std::filesystem::path& resultsCsv);

} // namespace conifer::bench
