#pragma once
// Bench results, without GL: one record per scenario x policy, the machine, the headline
// (level 0 against auto at the same view and size) and the scaling ratios; written as
// results.json, results.csv and a Markdown table. Unmeasurable values (GPU time where the
// driver's timestamps do not bracket the work, alpha where the reference is opaque
// everywhere, fragments without GL_ARB_pipeline_statistics_query, a speed-up without a
// level-0 record, flicker of a still view) are NaN in memory and null in JSON, empty in CSV,
// "n/a" in tables; GPU time and alpha carry the reason beside them.
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace conifer::bench {

struct Record {
    std::string scenario, group, policy;
    std::string level;           // scene.lod.level as asked ("0".."3", "auto")
    double lim1World = 0, lim2World = 0; // as the renderer resolved them (FrameStats)
    int width = 0, height = 0;
    int views = 0;               // cameras averaged (fly-through: path samples)
    int frames = 0;              // timed frames, all views together
    std::size_t trees = 0;       // instances in the scene
    double treesDrawnMean = 0;   // after culling, mean over views
    double treesPerLevelMean[4] = {0, 0, 0, 0};
    bool lodDrawn = false;       // some tree was drawn at a level other than 0 (false also
                                 // when every tree was culled: see treesPerLevelMean)
    double frameMsMedian = 0, frameMsP95 = 0;
    double gpuMsMedian = 0;      // NaN: not measurable, and gpuMsNullReason says why
    // CPU time of render() until its last draw call (FrameStats::submitMs), and whether the
    // levels were chosen and drawn by the GPU-driven frames (render/gpu_lod.hpp).
    double submitMsMedian = 0;
    bool gpuDriven = false;
    std::string gpuMsNullReason; // "" when gpuMsMedian is measured
    double fragmentsMedian = 0;  // fragment shader invocations per frame; NaN: not countable
    // Against the reference, on the tree pixels (bench/tree_metrics.hpp), pooled over views:
    double treeCoverage = 0;     // fraction of the frame in the tree mask, mean over views
    double treeRmse = 0, treePsnrDb = 0; // linear RGB over the tree pixels
    double treeSsim = 0;         // mean SSIM map over the tree pixels (the perceptual error)
    double treeSignalError = 0;  // tree signal / the reference's - 1
    // The model error (issue #16): the policy rendered at the reference's samples per pixel
    // (same sub-pixel offsets) against the reference, on the same tree pixels. Both are
    // supersampled alike, so the aliasing every 1-spp frame shares (~0.046 at 640x360 on the
    // fly-through, where the levels differ by ~0.004) cancels and what is left is the level's
    // own model error. The model image goes through half floats like the cached reference.
    double treeModelRmse = NAN, treeModelPsnrDb = NAN, treeModelSignalError = NAN;
    // The same on both images box-averaged over kModelErrorBlock^2 pixels (bench/
    // tree_metrics.hpp): the reference's own few-sample needle noise, a floor under every
    // level's full-resolution model error, mostly averages out. The Pareto check's error.
    double treeModelRmseBlock = NAN;
    // What the reference is: "0" (explicit needles, the truth) or a cheaper level where level 0
    // cannot be afforded (the default forest: level 2), at referenceSpp samples per pixel.
    std::string referenceLevel = "0";
    double alphaRmse = 0;        // on the tree pixels; NaN where alpha means nothing:
    std::string alphaNullReason; // why ("" when measured)
    // Against the reference, over the whole frame (mostly terrain and sky):
    double imageRmse = 0, imagePsnrDb = 0, imageSsim = 0, maxAbs = 0;
    // Flicker along the views' camera motions (NaN for still views): mean |frame-to-frame
    // luma change| over the tree pixels of each frame pair, of this policy at 1 spp and of the
    // reference over the same frames; excess = the difference; vsLevel0 = excess / level0's.
    int flickerPairs = 0;
    double flicker = NAN, flickerReference = NAN, flickerExcess = NAN, flickerExcessVsLevel0 = NAN;
    double speedupVsLevel0 = 0;  // frameMsMedian(level0) / frameMsMedian; NaN without level0
    double paperSeconds = 0;     // the seed's time for this scene; NaN: none
    // Non-empty: level 0 was not run for this scenario, nor its reference, because its
    // estimate exceeded Suite::maxLevel0Seconds ("level 0 would take about 2.1 h here ...").
    // Then the level0 record's frame times and every record's errors against the reference
    // (tree_*, image_*, alpha, flicker, tree coverage) are NaN, and this says why.
    std::string level0SkipReason;
    double level0EstimateSeconds = NAN; // world::estimateLevel0 of the scenario's level-0 work
    int referenceSpp = 0;               // of this scenario's references
    // GPU memory as the renderer reports it (render::FrameStats): tree prototype buffers and
    // unit meshes, and the tree instance buffer.
    double treeGeometryBytes = NAN, treeInstanceBytes = NAN;
    double treesLevel4Mean = 0;         // level 4 (the whole tree's volume), mean over views
};

struct Machine {
    std::string glRenderer, glVendor, glVersion, backend, cpuModel, date;
    unsigned threads = 0;        // std::thread::hardware_concurrency
    std::string lpNumThreads;    // $LP_NUM_THREADS (llvmpipe's rasteriser threads), "" unset
};

struct RunSettings {
    std::string command;         // as typed
    std::string suite;           // "quick" or "full"
    int width = 0, height = 0, warmupFrames = 0, timedFrames = 0, referenceSpp = 0;
    std::size_t referencesCached = 0, referencesRendered = 0;
    bool flythroughFromFile = true;
    double wallSeconds = 0;
};

struct BenchResults {
    Machine machine;
    RunSettings settings;
    std::vector<Record> records;
};

// Fills speedupVsLevel0 and flickerExcessVsLevel0 of every record from the "level0" record
// of the same scenario (NaN without one).
void computeLevel0Ratios(std::vector<Record>& records);

// Lines like "5.2 36 trees @320x180: level0 812 ms / auto 95 ms = 8.5x; PSNR 31.2 / 29.8 dB ...".
std::vector<std::string> headlineLines(const std::vector<Record>& records);
// Scaling ratios: frame time against trees (per policy), against resolution, and looking away.
std::vector<std::string> scalingLines(const std::vector<Record>& records);

nlohmann::json toJson(const Record& r);
nlohmann::json toJson(const BenchResults& results);
// The CSV columns, in order (the JSON record keys that are scalars).
const std::vector<std::string>& csvColumns();
std::string toCsv(const std::vector<Record>& records);
// Markdown table, with the seed's timings in their own column.
std::string markdownTable(const std::vector<Record>& records);

// Writes results.json and results.csv into `dir` (created); InputError when it cannot.
void writeResults(const std::filesystem::path& dir, const BenchResults& results);

// "5.2 36 trees" -> "5_2_36_trees" (file names; bench_plots.py's slug() is the same rule).
std::string fileSlug(const std::string& name);

// "model name" of /proc/cpuinfo, or "unknown".
std::string cpuModel();

} // namespace conifer::bench
