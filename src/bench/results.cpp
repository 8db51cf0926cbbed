#include "bench/results.hpp"

#include "bench/pareto_check.hpp"
#include "core/error.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>

namespace conifer::bench {

namespace {

nlohmann::json number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

std::string fixed(double v, int decimals) {
    if (!std::isfinite(v)) return "n/a";
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
    return buf;
}

std::string signedPercent(double v) {
    if (!std::isfinite(v)) return "n/a";
    char buf[64];
    std::snprintf(buf, sizeof buf, "%+.1f %%", 100 * v);
    return buf;
}

nlohmann::json reason(const std::string& why) { return why.empty() ? nlohmann::json(nullptr) : nlohmann::json(why); }

std::string csvField(const nlohmann::json& v) {
    if (v.is_null()) return "";
    if (v.is_string()) {
        std::string s = v.get<std::string>(), q = "\"";
        for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
        return q + "\"";
    }
    if (v.is_boolean()) return v.get<bool>() ? "true" : "false";
    if (v.is_number_float()) {
        char buf[64];
        std::snprintf(buf, sizeof buf, "%.6g", v.get<double>());
        return buf;
    }
    return v.dump();
}

const Record* find(const std::vector<Record>& records, const std::string& scenario, const std::string& policy) {
    for (const Record& r : records)
        if (r.scenario == scenario && r.policy == policy) return &r;
    return nullptr;
}

void writeText(const std::filesystem::path& file, const std::string& text) {
    const std::filesystem::path tmp = file.string() + ".tmp";
    {
        std::ofstream out(tmp, std::ios::binary);
        out << text;
        if (!out) throw InputError(file.string(), "cannot write");
    }
    std::error_code ec;
    std::filesystem::rename(tmp, file, ec);
    if (ec) throw InputError(file.string(), "cannot write: " + ec.message());
}

} // namespace

void computeLevel0Ratios(std::vector<Record>& records) {
    for (Record& r : records) {
        const Record* base = find(records, r.scenario, "level0");
        r.speedupVsLevel0 = base && r.frameMsMedian > 0 ? base->frameMsMedian / r.frameMsMedian : NAN;
        // NaN propagates from a still view; a level 0 that flickers no more than the
        // reference leaves no scale to compare with.
        r.flickerExcessVsLevel0 = base && base->flickerExcess > 0 ? r.flickerExcess / base->flickerExcess : NAN;
    }
}

std::vector<std::string> headlineLines(const std::vector<Record>& records) {
    std::vector<std::string> lines;
    for (const Record& a : records) {
        if (a.policy != "auto") continue;
        const Record* z = find(records, a.scenario, "level0");
        if (!z || !z->level0SkipReason.empty()) continue;
        std::ostringstream s;
        s << a.scenario << " @" << a.width << "x" << a.height << ": level0 " << fixed(z->frameMsMedian, 1)
          << " ms / auto " << fixed(a.frameMsMedian, 1) << " ms = " << fixed(z->frameMsMedian / a.frameMsMedian, 2)
          << "x; on the trees (" << fixed(100 * a.treeCoverage, 1) << " % of the frame): level0 PSNR "
          << fixed(z->treePsnrDb, 1) << " dB SSIM " << fixed(z->treeSsim, 3) << " signal "
          << signedPercent(z->treeSignalError) << ", auto PSNR " << fixed(a.treePsnrDb, 1) << " dB SSIM "
          << fixed(a.treeSsim, 3) << " signal " << signedPercent(a.treeSignalError)
          << (std::isfinite(a.flickerExcessVsLevel0)
                  ? "; auto's excess flicker " + fixed(100 * a.flickerExcessVsLevel0, 0) + " % of level0's"
                  : "")
          << (a.lodDrawn || !(a.treesPerLevelMean[0] > 0) ? "" : " (auto drew every tree at level 0: no LOD in this renderer)");
        lines.push_back(s.str());
    }
    return lines;
}

std::vector<std::string> scalingLines(const std::vector<Record>& records) {
    std::vector<std::string> lines;
    for (const std::string policy : {"level0", "auto"}) {
        // Against trees: the §5.2 scenes and the large forests, each from its scene camera.
        std::vector<const Record*> byTrees;
        for (const Record& r : records)
            if (r.policy == policy && (r.group == "5.2" || r.group == "large")) byTrees.push_back(&r);
        std::sort(byTrees.begin(), byTrees.end(), [](auto* a, auto* b) { return a->trees < b->trees; });
        if (byTrees.size() >= 2) {
            std::ostringstream s;
            s << "frame time vs trees (" << policy << "):";
            for (const Record* r : byTrees) s << " " << r->trees << "->" << fixed(r->frameMsMedian, 1) << "ms";
            const Record& f = *byTrees.front();
            const Record& l = *byTrees.back();
            s << "; trees x" << fixed(double(l.trees) / double(f.trees), 1) << " -> time x"
              << fixed(l.frameMsMedian / f.frameMsMedian, 2);
            lines.push_back(s.str());
        }
        // Against resolution: the 204-tree scene camera at several sizes.
        std::vector<const Record*> bySize;
        for (const Record& r : records)
            if (r.policy == policy && (r.group == "resolution" || r.scenario == "5.2 204 trees")) bySize.push_back(&r);
        std::sort(bySize.begin(), bySize.end(), [](auto* a, auto* b) { return a->width * a->height < b->width * b->height; });
        if (bySize.size() >= 2) {
            std::ostringstream s;
            s << "frame time vs resolution (" << policy << ", 204 trees):";
            for (const Record* r : bySize) s << " " << r->width << "x" << r->height << "->" << fixed(r->frameMsMedian, 1) << "ms";
            const Record& f = *bySize.front();
            const Record& l = *bySize.back();
            s << "; pixels x" << fixed(double(l.width * l.height) / double(f.width * f.height), 1) << " -> time x"
              << fixed(l.frameMsMedian / f.frameMsMedian, 2);
            lines.push_back(s.str());
        }
        const Record* away = find(records, "204 trees looking away", policy);
        const Record* facing = find(records, "5.2 204 trees", policy);
        if (away && facing) {
            std::ostringstream s;
            s << "looking away from the forest (" << policy << ", 204 trees): " << fixed(away->frameMsMedian, 1)
              << " ms vs " << fixed(facing->frameMsMedian, 1) << " ms facing it = x"
              << fixed(away->frameMsMedian / facing->frameMsMedian, 3) << " (trees drawn "
              << fixed(away->treesDrawnMean, 0) << " of " << away->trees << ")";
            lines.push_back(s.str());
        }
    }
    // The scale group (issue #14): one view, 10^3 -> 10^4 -> 10^5 trees; per policy the frame
    // time, fragments and CPU submission time, and their ratio for each 10x trees.
    std::vector<std::string> scalePolicies;
    for (const Record& r : records)
        if (r.group == "scale" && std::find(scalePolicies.begin(), scalePolicies.end(), r.policy) == scalePolicies.end())
            scalePolicies.push_back(r.policy);
    for (const std::string& policy : scalePolicies) {
        std::vector<const Record*> rs;
        for (const Record& r : records)
            if (r.group == "scale" && r.policy == policy && std::isfinite(r.frameMsMedian)) rs.push_back(&r);
        std::sort(rs.begin(), rs.end(), [](auto* a, auto* b) { return a->trees < b->trees; });
        if (rs.size() < 2) continue;
        std::ostringstream s;
        s << "scale (" << policy << "):";
        for (const Record* r : rs)
            s << " " << r->trees << " trees " << fixed(r->frameMsMedian, 1) << " ms, "
              << (std::isfinite(r->fragmentsMedian) ? fixed(r->fragmentsMedian / 1e6, 2) + " M fragments" : "n/a fragments")
              << ", submit " << fixed(r->submitMsMedian, 1) << " ms;";
        s << " per 10x trees:";
        for (std::size_t i = 1; i < rs.size(); ++i) {
            const Record& a = *rs[i - 1];
            const Record& b = *rs[i];
            // Normalised to a factor of 10 in trees (log-log slope), as the issue's goal is stated.
            const double decades = std::log10(double(b.trees) / double(a.trees));
            auto per10 = [&](double x, double y) { return decades > 0 ? std::pow(y / x, 1.0 / decades) : NAN; };
            s << (i > 1 ? ";" : "") << " " << a.trees << "->" << b.trees << " time x"
              << fixed(per10(a.frameMsMedian, b.frameMsMedian), 2) << " fragments x"
              << fixed(per10(a.fragmentsMedian, b.fragmentsMedian), 2) << " submit x"
              << fixed(per10(a.submitMsMedian, b.submitMsMedian), 2);
        }
        lines.push_back(s.str());
    }
    return lines;
}

nlohmann::json toJson(const Record& r) {
    return {
        {"scenario", r.scenario},
        {"group", r.group},
        {"policy", r.policy},
        {"level", r.level},
        {"lim1_m", number(r.lim1World)},
        {"lim2_m", number(r.lim2World)},
        {"width", r.width},
        {"height", r.height},
        {"views", r.views},
        {"frames", r.frames},
        {"trees", r.trees},
        {"trees_drawn_mean", number(r.treesDrawnMean)},
        {"trees_level0_mean", number(r.treesPerLevelMean[0])},
        {"trees_level1_mean", number(r.treesPerLevelMean[1])},
        {"trees_level2_mean", number(r.treesPerLevelMean[2])},
        {"trees_level3_mean", number(r.treesPerLevelMean[3])},
        {"trees_level4_mean", number(r.treesLevel4Mean)},
        {"lod_drawn", r.lodDrawn},
        {"frame_ms_median", number(r.frameMsMedian)},
        {"frame_ms_p95", number(r.frameMsP95)},
        {"gpu_ms_median", number(r.gpuMsMedian)},
        {"gpu_ms_null_reason", reason(r.gpuMsNullReason)},
        {"submit_ms_median", number(r.submitMsMedian)},
        {"gpu_driven", r.gpuDriven},
        {"fragments_median", number(r.fragmentsMedian)},
        {"tree_coverage", number(r.treeCoverage)},
        {"tree_rmse", number(r.treeRmse)},
        {"tree_psnr_db", number(r.treePsnrDb)},
        {"tree_ssim", number(r.treeSsim)},
        {"tree_signal_error", number(r.treeSignalError)},
        {"tree_model_rmse", number(r.treeModelRmse)},
        {"tree_model_psnr_db", number(r.treeModelPsnrDb)},
        {"tree_model_signal_error", number(r.treeModelSignalError)},
        {"tree_model_rmse_4x4", number(r.treeModelRmseBlock)},
        {"reference_level", r.referenceLevel},
        {"alpha_error", number(r.alphaRmse)},
        {"alpha_error_null_reason", reason(r.alphaNullReason)},
        {"image_rmse", number(r.imageRmse)},
        {"image_psnr_db", number(r.imagePsnrDb)},
        {"image_ssim", number(r.imageSsim)},
        {"max_abs_error", number(r.maxAbs)},
        {"flicker_pairs", r.flickerPairs},
        {"flicker", number(r.flicker)},
        {"flicker_reference", number(r.flickerReference)},
        {"flicker_excess", number(r.flickerExcess)},
        {"flicker_excess_vs_level0", number(r.flickerExcessVsLevel0)},
        {"speedup_vs_level0", number(r.speedupVsLevel0)},
        {"paper_seconds", number(r.paperSeconds)},
        {"reference_spp", r.referenceSpp},
        {"level0_estimate_s", number(r.level0EstimateSeconds)},
        {"level0_skip_reason", reason(r.level0SkipReason)},
        {"tree_geometry_bytes", number(r.treeGeometryBytes)},
        {"tree_instance_bytes", number(r.treeInstanceBytes)},
    };
}

nlohmann::json toJson(const BenchResults& res) {
    nlohmann::json records = nlohmann::json::array();
    for (const Record& r : res.records) records.push_back(toJson(r));
    nlohmann::json pareto = nlohmann::json::array();
    for (const ParetoVerdict& v : paretoVerdicts(res.records)) pareto.push_back(toJson(v));
    const Machine& m = res.machine;
    const RunSettings& s = res.settings;
    return {
        {"format", "conifer-bench"},
        {"version", 1},
        {"machine",
         {{"gl_renderer", m.glRenderer}, {"gl_vendor", m.glVendor}, {"gl_version", m.glVersion},
          {"backend", m.backend}, {"cpu_model", m.cpuModel}, {"threads", m.threads},
          {"lp_num_threads", m.lpNumThreads.empty() ? nlohmann::json(nullptr) : nlohmann::json(m.lpNumThreads)},
          {"date", m.date}}},
        {"settings",
         {{"command", s.command}, {"suite", s.suite}, {"width", s.width}, {"height", s.height},
          {"warmup_frames", s.warmupFrames}, {"timed_frames", s.timedFrames}, {"reference_spp", s.referenceSpp},
          {"references_cached", s.referencesCached}, {"references_rendered", s.referencesRendered},
          {"flythrough_from_file", s.flythroughFromFile}, {"wall_seconds", number(s.wallSeconds)}}},
        {"paper_hardware_note", "paper_seconds: the seed's own times (§5.1, §5.2), one image by a cone-tracer "
                                "on the paper's hardware; not comparable with frame times, shown beside them"},
        {"records", records},
        {"headline", headlineLines(res.records)},
        {"scaling", scalingLines(res.records)},
        {"pareto_time_tolerance", kParetoTimeTolerance},
        {"pareto", pareto},
    };
}

const std::vector<std::string>& csvColumns() {
    // The order of toJson(Record) above (a JSON object's own order is alphabetical).
    static const std::vector<std::string> columns = {
        "scenario", "group", "policy", "level", "lim1_m", "lim2_m", "width", "height", "views", "frames",
        "trees", "trees_drawn_mean", "trees_level0_mean", "trees_level1_mean", "trees_level2_mean",
        "trees_level3_mean", "trees_level4_mean", "lod_drawn", "frame_ms_median", "frame_ms_p95", "gpu_ms_median",
        "gpu_ms_null_reason", "submit_ms_median", "gpu_driven", "fragments_median", "tree_coverage", "tree_rmse", "tree_psnr_db", "tree_ssim",
        "tree_signal_error", "tree_model_rmse", "tree_model_psnr_db", "tree_model_signal_error", "tree_model_rmse_4x4",
        "reference_level",
        "alpha_error", "alpha_error_null_reason", "image_rmse", "image_psnr_db",
        "image_ssim", "max_abs_error", "flicker_pairs", "flicker", "flicker_reference", "flicker_excess",
        "flicker_excess_vs_level0", "speedup_vs_level0", "paper_seconds", "reference_spp", "level0_estimate_s",
        "level0_skip_reason", "tree_geometry_bytes", "tree_instance_bytes"};
    return columns;
}

std::string toCsv(const std::vector<Record>& records) {
    std::ostringstream out;
    const auto& cols = csvColumns();
    for (std::size_t i = 0; i < cols.size(); ++i) out << (i ? "," : "") << cols[i];
    out << "\n";
    for (const Record& r : records) {
        const nlohmann::json j = toJson(r);
        for (std::size_t i = 0; i < cols.size(); ++i) out << (i ? "," : "") << csvField(j.at(cols[i]));
        out << "\n";
    }
    return out.str();
}

std::string markdownTable(const std::vector<Record>& records) {
    std::ostringstream t;
    t << "| scenario | policy | size | trees (drawn) | trees at L0/L1/L2/L3/L4 | frame ms median | p95 | GPU ms | "
         "fragments | tree pixels % | tree PSNR dB | tree SSIM | tree signal | tree model RMSE, 4x4 (ref.) | image PSNR dB | alpha RMSE | "
         "flicker excess (x L0's) | speed-up vs L0 | paper s (cone-tracer, 1 image) | tree memory (geometry "
         "MB + instances kB) |\n"
      << "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    for (const Record& r : records) {
        std::string flicker = "n/a";
        if (std::isfinite(r.flickerExcess)) {
            char buf[64];
            std::snprintf(buf, sizeof buf, "%.4f", r.flickerExcess);
            flicker = buf;
            if (std::isfinite(r.flickerExcessVsLevel0)) flicker += " (" + fixed(r.flickerExcessVsLevel0, 2) + ")";
        }
        t << "| " << r.scenario << " | " << r.policy << " | " << r.width << "x" << r.height << " | " << r.trees
          << " (" << fixed(r.treesDrawnMean, 0) << ") | "
          << (std::isfinite(r.treesPerLevelMean[0])
                  ? fixed(r.treesPerLevelMean[0], 0) + "/" + fixed(r.treesPerLevelMean[1], 0) + "/" +
                        fixed(r.treesPerLevelMean[2], 0) + "/" + fixed(r.treesPerLevelMean[3], 0) + "/" +
                        fixed(r.treesLevel4Mean, 0)
                  : "n/a") // a skipped level 0
          << " | " << fixed(r.frameMsMedian, 1) << " | "
          << fixed(r.frameMsP95, 1) << " | " << fixed(r.gpuMsMedian, 1) << " | "
          << (std::isfinite(r.fragmentsMedian) ? fixed(r.fragmentsMedian / 1e6, 2) + " M" : "n/a") << " | "
          << fixed(100 * r.treeCoverage, 1) << " | " << fixed(r.treePsnrDb, 1) << " | " << fixed(r.treeSsim, 3)
          << " | " << signedPercent(r.treeSignalError) << " | "
          << (std::isfinite(r.treeModelRmse) ? fixed(r.treeModelRmse, 4) + ", " + fixed(r.treeModelRmseBlock, 4) +
                                                    " (L" + r.referenceLevel + " " +
                                                    std::to_string(r.referenceSpp) + " spp)"
                                              : "n/a")
          << " | " << fixed(r.imagePsnrDb, 1) << " | "
          << fixed(r.alphaRmse, 4) << " | " << flicker << " | "
          << (std::isfinite(r.speedupVsLevel0) ? fixed(r.speedupVsLevel0, 2) + "x" : "n/a") << " | "
          << (std::isfinite(r.paperSeconds) ? fixed(r.paperSeconds, 0) : "") << " | "
          << (std::isfinite(r.treeGeometryBytes) ? fixed(r.treeGeometryBytes / 1e6, 1) + " + " +
                                                       fixed(r.treeInstanceBytes / 1e3, 1)
                                                 : "n/a")
          << " |\n";
    }
    // The reasons for the null columns, once each.
    std::vector<std::string> reasons;
    for (const Record& r : records)
        for (const std::string& why : {r.gpuMsNullReason.empty() ? "" : "GPU ms n/a: " + r.gpuMsNullReason,
                                       r.alphaNullReason.empty() ? "" : "alpha RMSE n/a: " + r.alphaNullReason}) {
            // The measured figure inside a reason differs per record: keep the first of each kind.
            const std::string kind = why.substr(0, why.find(':'));
            if (!why.empty() && std::none_of(reasons.begin(), reasons.end(), [&](const std::string& x) {
                    return x.compare(0, kind.size(), kind) == 0;
                }))
                reasons.push_back(why);
        }
    // A skipped level 0 once per scenario: its estimate differs per scene.
    for (const Record& r : records)
        if (r.policy == "level0" && !r.level0SkipReason.empty())
            reasons.push_back(r.scenario + ": level 0 and the reference n/a: " + r.level0SkipReason);
    if (!reasons.empty()) t << "\n";
    for (const std::string& why : reasons) t << why << "\n";
    // Issue #17: is each auto policy on the time-vs-error front of the fixed levels?
    const std::vector<ParetoVerdict> verdicts = paretoVerdicts(records);
    if (!verdicts.empty()) {
        char tol[32];
        std::snprintf(tol, sizeof tol, "%.0f %%", 100 * kParetoTimeTolerance);
        t << "\nPareto check (a fixed level dominates when it is faster by more than " << tol
          << " and at least as accurate; error = the model error on 4x4 blocks of the tree pixels where measured):\n\n"
          << "| scenario | policy | error (reference) | frame ms | error | verdict |\n|---|---|---|---|---|---|\n";
        for (const ParetoVerdict& v : verdicts)
            t << "| " << v.scenario << " | " << v.policy << " | " << v.metric << " (" << v.reference << ") | "
              << fixed(v.frameMs, 1) << " | " << (std::isfinite(v.error) ? fixed(v.error, 4) : "n/a") << " | "
              << describe(v) << " |\n";
    }
    return t.str();
}

void writeResults(const std::filesystem::path& dir, const BenchResults& results) {
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec || !std::filesystem::is_directory(dir)) throw InputError(dir.string(), "cannot create the output folder");
    writeText(dir / "results.json", toJson(results).dump(2) + "\n");
    writeText(dir / "results.csv", toCsv(results.records));
    writeText(dir / "results.md", markdownTable(results.records));
}

std::string fileSlug(const std::string& name) {
    std::string s;
    for (char c : name) {
        const bool keep = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9');
        if (keep) s += c;
        else if (!s.empty() && s.back() != '_') s += '_';
    }
    while (!s.empty() && s.back() == '_') s.pop_back();
    return s.empty() ? "scenario" : s;
}

std::string cpuModel() {
    std::ifstream in("/proc/cpuinfo");
    for (std::string line; std::getline(in, line);) {
        if (line.rfind("model name", 0) == 0) {
            const auto colon = line.find(':');
            if (colon != std::string::npos) {
                std::string v = line.substr(colon + 1);
                v.erase(0, v.find_first_not_of(" \t"));
                return v;
            }
        }
    }
    return "unknown";
}

} // namespace conifer::bench
