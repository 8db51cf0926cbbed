#pragma once
// The Pareto check of issue #17, without GL: on each scenario, is `auto` (and each variant of
// it) on the time-against-error front of the fixed levels? A fixed level dominates a policy
// when it is faster and at least as accurate on the tree pixels. The error is the model error
// (Record::treeModelRmse: both supersampled alike, so the aliasing that every 1-spp frame
// shares cancels), on 4x4 blocks (Record::treeModelRmseBlock: the reference's own few-sample
// noise averages out) where it was measured, else the 1-spp tree RMSE.
#include "bench/results.hpp"

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace conifer::bench {

// Frame times on a shared machine move by 10-40 % between neighbouring runs (docs/bench.md):
// a fixed level counts as faster only when its median is below the policy's by more than this
// fraction, so that a level drawing the same trees as auto does not "dominate" it by noise.
constexpr double kParetoTimeTolerance = 0.10;

// Relative difference of error under which a fixed level that drew the same trees per level
// as the checked policy counts as the same draw (ParetoComparison::sameDraw).
constexpr double kSameDrawErrorTolerance = 1e-3;

struct ParetoComparison {
    std::string policy;  // the fixed level ("level2")
    double frameMs = 0, error = 0;
    double speedup = 0;    // the checked policy's frame time / this level's (> 1: this is faster)
    double errorRatio = 0; // this level's error / the checked policy's (<= 1: at least as accurate)
    bool faster = false;   // speedup > 1 + tolerance
    bool atLeastAsAccurate = false; // error <= the policy's
    // It drew the same trees at the same levels as the checked policy, to the same error within
    // kSameDrawErrorTolerance (auto
    // at level 2 everywhere against level 2): the same work, so a time difference is noise of
    // the machine, not a better policy; it does not dominate.
    bool sameDraw = false;
    bool dominates() const { return faster && atLeastAsAccurate && !sameDraw; }
};

struct ParetoVerdict {
    std::string scenario, policy;
    std::string metric;        // "tree_model_rmse_4x4", "tree_rmse", or "frame time only"
    std::string reference;     // "level 0 at 16 spp"
    double frameMs = 0, error = 0;
    std::vector<ParetoComparison> fixedLevels; // every fixed level with both figures
    // Without errors (no reference: level 0 skipped, the scale group) the verdict is by time
    // alone: a fixed level can dominate only by being faster, so with none faster the policy is
    // on the front whatever the errors; with one faster there is no verdict, unless it drew
    // the same trees at the same levels (the same image: its speed-up is noise, sameDraw).
    bool timeOnly = false;
    // Non-empty: no verdict (no fixed level measured, or a faster one whose error is unknown),
    // and why.
    std::string noVerdictReason;
    bool onFront() const;                           // false without a verdict
    std::vector<const ParetoComparison*> dominatedBy() const; // most speed-up first
};

// One verdict per scenario and policy of level "auto" (auto, auto_lim_x0.5, ...), in the
// records' order. The fixed levels are the records of the same scenario whose level is not
// "auto" and whose time and error are finite; the metric is the model error where the policy
// and at least one fixed level have it, else the 1-spp tree RMSE, else frame time alone.
std::vector<ParetoVerdict> paretoVerdicts(const std::vector<Record>& records,
                                          double timeTolerance = kParetoTimeTolerance);

// "on the front (level0 13.90x the time at 0.000203x the error; level4 4.79x faster but 1.11x the
// error)" or "dominated by level4: 4.38x faster at 0.94x the error".
std::string describe(const ParetoVerdict& v);

nlohmann::json toJson(const ParetoVerdict& v);

} // namespace conifer::bench
