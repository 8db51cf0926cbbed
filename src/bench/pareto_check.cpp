#include "bench/pareto_check.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace conifer::bench {

namespace {

std::string ratio(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.2fx", v);
    return buf;
}

// An error ratio: 3 significant digits, so that the reference itself (~1e-4x) does not read 0.00x.
std::string errorRatio(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.3gx", v);
    return buf;
}

nlohmann::json finiteOrNull(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

bool usable(double ms, double error) { return std::isfinite(ms) && ms > 0 && std::isfinite(error) && error >= 0; }

// Both drew the same number of trees at each level (means over the scenario's views).
bool sameTreesPerLevel(const Record& a, const Record& b) {
    bool same = a.treesLevel4Mean == b.treesLevel4Mean;
    for (int l = 0; l < 4; ++l) same = same && a.treesPerLevelMean[l] == b.treesPerLevelMean[l];
    return same;
}

} // namespace

bool ParetoVerdict::onFront() const {
    return noVerdictReason.empty() &&
           std::none_of(fixedLevels.begin(), fixedLevels.end(), [](const ParetoComparison& c) { return c.dominates(); });
}

std::vector<const ParetoComparison*> ParetoVerdict::dominatedBy() const {
    std::vector<const ParetoComparison*> out;
    for (const ParetoComparison& c : fixedLevels)
        if (c.dominates()) out.push_back(&c);
    std::stable_sort(out.begin(), out.end(), [](auto* a, auto* b) { return a->speedup > b->speedup; });
    return out;
}

std::vector<ParetoVerdict> paretoVerdicts(const std::vector<Record>& records, double timeTolerance) {
    std::vector<ParetoVerdict> out;
    for (const Record& p : records) {
        if (p.level != "auto") continue;
        std::vector<const Record*> fixed;
        for (const Record& r : records)
            if (r.scenario == p.scenario && r.level != "auto") fixed.push_back(&r);
        // The model error where the policy and some fixed level have it, else the 1-spp one.
        const bool model = std::isfinite(p.treeModelRmseBlock) &&
                           std::any_of(fixed.begin(), fixed.end(), [](const Record* r) {
                               return usable(r->frameMsMedian, r->treeModelRmseBlock);
                           });
        auto errorOf = [&](const Record& r) { return model ? r.treeModelRmseBlock : r.treeRmse; };
        ParetoVerdict v;
        v.scenario = p.scenario;
        v.policy = p.policy;
        v.metric = model ? "tree_model_rmse_4x4" : "tree_rmse";
        v.reference = "level " + p.referenceLevel + " at " + std::to_string(p.referenceSpp) + " spp";
        v.frameMs = p.frameMsMedian;
        v.error = errorOf(p);
        for (const Record* r : fixed) {
            if (!usable(r->frameMsMedian, errorOf(*r))) continue;
            ParetoComparison c;
            c.policy = r->policy;
            c.frameMs = r->frameMsMedian;
            c.error = errorOf(*r);
            c.speedup = p.frameMsMedian / r->frameMsMedian;
            c.errorRatio = v.error > 0 ? c.error / v.error : (c.error > 0 ? INFINITY : 1.0);
            c.faster = c.speedup > 1.0 + timeTolerance;
            c.atLeastAsAccurate = c.error <= v.error;
            const bool sameTrees = sameTreesPerLevel(*r, p);
            // To 0.1 %: the CPU and GPU level paths, or a limit moved without moving a tree,
            // draw the same trees in another order or fade (measured 2e-4 and 5e-5 apart).
            c.sameDraw = sameTrees && std::abs(c.error - v.error) <= kSameDrawErrorTolerance * std::max(v.error, 1e-12);
            v.fixedLevels.push_back(c);
        }
        const bool timed = std::isfinite(p.frameMsMedian) && p.frameMsMedian > 0;
        if (timed && (!std::isfinite(v.error) || v.fixedLevels.empty())) {
            // No error to compare: by time alone (see ParetoVerdict::timeOnly).
            v.timeOnly = true;
            v.metric = "frame time only";
            v.reference = "none";
            v.error = NAN;
            v.fixedLevels.clear();
            std::string faster;
            for (const Record* r : fixed) {
                if (!(std::isfinite(r->frameMsMedian) && r->frameMsMedian > 0)) continue;
                ParetoComparison c;
                c.policy = r->policy;
                c.frameMs = r->frameMsMedian;
                c.error = NAN;
                c.errorRatio = NAN;
                c.speedup = p.frameMsMedian / r->frameMsMedian;
                c.faster = c.speedup > 1.0 + timeTolerance;
                // The same trees at the same levels (the default forest: auto draws every tree
                // at level 4) is the same image whatever its error: faster is noise there.
                c.sameDraw = sameTreesPerLevel(*r, p);
                if (c.faster && !c.sameDraw) faster += (faster.empty() ? "" : ", ") + c.policy + " " + ratio(c.speedup) + " faster";
                v.fixedLevels.push_back(c);
            }
            const std::string why = p.level0SkipReason.empty() ? "no error against a reference"
                                                              : "no reference (" + p.level0SkipReason + ")";
            if (v.fixedLevels.empty())
                v.noVerdictReason = "no fixed level with a frame time in this scenario";
            else if (!faster.empty())
                v.noVerdictReason = faster + ", and " + why + " to say whether it is as accurate";
        } else if (!timed) {
            v.noVerdictReason = "no frame time for " + p.policy;
        }
        out.push_back(std::move(v));
    }
    return out;
}

std::string describe(const ParetoVerdict& v) {
    if (!v.noVerdictReason.empty()) return "no verdict: " + v.noVerdictReason;
    const auto dom = v.dominatedBy();
    std::string s;
    if (!dom.empty()) {
        s = "dominated by ";
        for (std::size_t i = 0; i < dom.size(); ++i)
            s += (i ? "; " : "") + dom[i]->policy + ": " + ratio(dom[i]->speedup) + " faster at " +
                 errorRatio(dom[i]->errorRatio) + " the error";
        return s;
    }
    s = v.timeOnly ? "on the front by time alone, no fixed level faster (" : "on the front (";
    for (std::size_t i = 0; i < v.fixedLevels.size(); ++i) {
        const ParetoComparison& c = v.fixedLevels[i];
        s += (i ? "; " : "") + c.policy + " ";
        if (v.timeOnly && c.sameDraw) s += "draws the same trees at the same levels (" + ratio(1.0 / c.speedup) +
                                           " the time: noise)";
        else if (v.timeOnly) s += ratio(1.0 / c.speedup) + " the time";
        else if (c.sameDraw) s += "draws the same trees at the same levels, same error (" + ratio(1.0 / c.speedup) +
                                  " the time: noise)";
        else if (c.faster) s += ratio(c.speedup) + " faster but " + errorRatio(c.errorRatio) + " the error";
        else if (c.atLeastAsAccurate) s += ratio(1.0 / c.speedup) + " the time at " + errorRatio(c.errorRatio) + " the error";
        else s += ratio(1.0 / c.speedup) + " the time and " + errorRatio(c.errorRatio) + " the error";
    }
    return s + ")";
}

nlohmann::json toJson(const ParetoVerdict& v) {
    nlohmann::json levels = nlohmann::json::array();
    for (const ParetoComparison& c : v.fixedLevels)
        levels.push_back({{"policy", c.policy},
                          {"frame_ms_median", finiteOrNull(c.frameMs)},
                          {"error", finiteOrNull(c.error)},
                          {"speedup", finiteOrNull(c.speedup)},
                          {"error_ratio", finiteOrNull(c.errorRatio)},
                          {"faster", c.faster},
                          {"at_least_as_accurate", c.atLeastAsAccurate},
                          {"same_draw", c.sameDraw},
                          {"dominates", c.dominates()}});
    nlohmann::json dominated = nlohmann::json::array();
    for (const ParetoComparison* c : v.dominatedBy()) dominated.push_back(c->policy);
    return {{"scenario", v.scenario},
            {"policy", v.policy},
            {"metric", v.metric},
            {"time_only", v.timeOnly},
            {"reference", v.reference},
            {"frame_ms_median", finiteOrNull(v.frameMs)},
            {"error", finiteOrNull(v.error)},
            {"on_front", v.noVerdictReason.empty() ? nlohmann::json(v.onFront()) : nlohmann::json(nullptr)},
            {"no_verdict_reason", v.noVerdictReason.empty() ? nlohmann::json(nullptr) : nlohmann::json(v.noVerdictReason)},
            {"dominated_by", dominated},
            {"fixed_levels", levels},
            {"summary", describe(v)}};
}

} // namespace conifer::bench
