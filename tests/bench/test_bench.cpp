// BenchCpu: the bench's GL-free parts. No GL context is needed.
#include "bench/frame_statistics.hpp"
#include "bench/pareto_check.hpp"
#include "bench/reference_cache.hpp"
#include "bench/report_plots.hpp"
#include "bench/results.hpp"
#include "bench/tree_metrics.hpp"
#include "bench/suite.hpp"
#include "core/error.hpp"
#include "core/rng.hpp"
#include "image/image_diff.hpp"
#include "image/image_file.hpp"
#include "scene/scene.hpp"
#include "viewer/camera_path.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <set>
#include <cstdlib>
#include <glm/geometric.hpp>

using namespace conifer;
using namespace conifer::bench;

namespace {

const std::filesystem::path kAssets = CONIFER_TEST_ASSETS;

std::filesystem::path tempDir(const std::string& name) {
    auto d = std::filesystem::temp_directory_path() / ("conifer_test_bench_" + name);
    std::filesystem::remove_all(d);
    std::filesystem::create_directories(d);
    return d;
}

// Brute force of the R-7 definition: the piecewise-linear interpolant through the points
// ((k / (n - 1)) * 100, x_(k)) of the sorted samples, evaluated at p by scanning segments.
double percentileBruteForce(std::vector<double> x, double p) {
    std::sort(x.begin(), x.end());
    if (x.size() == 1) return x[0];
    for (std::size_t k = 0; k + 1 < x.size(); ++k) {
        const double p0 = 100.0 * k / (x.size() - 1), p1 = 100.0 * (k + 1) / (x.size() - 1);
        if (p >= p0 && p <= p1) return x[k] + (p - p0) / (p1 - p0) * (x[k + 1] - x[k]);
    }
    return x.back();
}

} // namespace

TEST(BenchCpu, PercentileKnownValues) {
    EXPECT_DOUBLE_EQ(median({3, 1, 2}), 2);
    EXPECT_DOUBLE_EQ(median({4, 1, 3, 2}), 2.5);
    EXPECT_DOUBLE_EQ(percentile({1, 2, 3, 4, 5}, 0), 1);
    EXPECT_DOUBLE_EQ(percentile({1, 2, 3, 4, 5}, 100), 5);
    // NumPy: np.percentile([1..10], 95) = 9.55.
    EXPECT_NEAR(percentile({10, 9, 8, 7, 6, 5, 4, 3, 2, 1}, 95), 9.55, 1e-12);
    EXPECT_TRUE(std::isnan(median({})));
}

TEST(BenchCpu, PercentileMatchesBruteForceOnRandomSamples) {
    Rng rng(42);
    double worst = 0;
    for (int trial = 0; trial < 200; ++trial) {
        std::vector<double> x(1 + rng.below(40));
        for (double& v : x) v = rng.uniform(0.0, 100.0);
        for (double p : {0.0, 5.0, 50.0, 95.0, 99.0, 100.0, rng.uniform(0.0, 100.0)})
            worst = std::max(worst, std::abs(percentile(x, p) - percentileBruteForce(x, p)));
    }
    EXPECT_LT(worst, 1e-9);
}

TEST(BenchCpu, ParetoFrontMatchesQuadraticScan) {
    Rng rng(7);
    for (int trial = 0; trial < 100; ++trial) {
        std::vector<CostErrorPoint> pts(1 + rng.below(30));
        // Integer-valued coordinates, so ties and duplicates happen.
        for (auto& p : pts) p = {static_cast<double>(rng.below(10)), static_cast<double>(rng.below(10))};
        const auto front = paretoFront(pts);
        std::set<std::size_t> inFront(front.begin(), front.end());
        for (std::size_t i = 0; i < pts.size(); ++i) {
            bool dominated = false, duplicateEarlier = false;
            for (std::size_t j = 0; j < pts.size(); ++j) {
                if (j == i) continue;
                const bool le = pts[j].costMs <= pts[i].costMs && pts[j].error <= pts[i].error;
                const bool lt = pts[j].costMs < pts[i].costMs || pts[j].error < pts[i].error;
                dominated = dominated || (le && lt);
                duplicateEarlier = duplicateEarlier || (j < i && pts[j].costMs == pts[i].costMs && pts[j].error == pts[i].error);
            }
            EXPECT_EQ(inFront.count(i) == 1, !dominated && !duplicateEarlier) << "trial " << trial << " point " << i;
        }
        for (std::size_t k = 1; k < front.size(); ++k) {
            EXPECT_LT(pts[front[k - 1]].costMs, pts[front[k]].costMs);
            EXPECT_GT(pts[front[k - 1]].error, pts[front[k]].error);
        }
    }
}

TEST(BenchCpu, SuitesNameExistingScenesAndThePapersTimes) {
    const Suite q = quickSuite(kAssets);
    ASSERT_EQ(q.scenarios.size(), 2u);
    EXPECT_EQ(q.scenarios[0].group, "5.1");
    EXPECT_EQ(q.scenarios[1].group, "5.2");
    ASSERT_EQ(q.policies.size(), 2u);
    EXPECT_EQ(q.policies[0].level, "0");
    EXPECT_EQ(q.policies[1].level, "auto");
    EXPECT_EQ(q.referenceSpp, 16);
    bool fromFile = false;
    const Suite f = fullSuite(kAssets, 5, &fromFile);
    EXPECT_TRUE(fromFile); // assets/paths/ has the recorded fly-through
    std::set<std::string> names;
    double paperTotal = 0;
    int paperCount = 0;
    for (const Scenario& s : f.scenarios) {
        EXPECT_TRUE(names.insert(s.name).second) << "duplicate " << s.name;
        EXPECT_FALSE(s.views.empty()) << s.name;
        // Every scene loads (strict parse: a typo in a bench scene fails here).
        const scene::Scene sc = scene::loadScene(s.sceneFile);
        EXPECT_EQ(s.name.find(','), std::string::npos) << "--only splits at commas: " << s.name;
        if (s.group == "5.2") {
            EXPECT_EQ(sc.forest.count, std::stoi(s.name.substr(4))) << s.name;
        }
        if (s.group == "large") {
            EXPECT_EQ(sc.forest.count, std::stoi(s.name)) << s.name;
        }
        if (s.paperSeconds) {
            paperTotal += *s.paperSeconds;
            ++paperCount;
        }
        for (const std::string& p : s.policies)
            EXPECT_TRUE(std::any_of(f.policies.begin(), f.policies.end(), [&](const Policy& x) { return x.name == p; }))
                << s.name << " names unknown policy " << p;
    }
    // Seed §5.1: 3+4+21+61+26+66+159 = 340 s; §5.2: 85+120+240+380+440+550+620+1000 = 3435 s.
    EXPECT_EQ(paperCount, 15);
    EXPECT_DOUBLE_EQ(paperTotal, 340 + 3435);
    std::vector<double> factors;
    for (const Scenario& s : f.scenarios)
        if (s.group == "resolution") factors.push_back(s.sizeFactor);
    EXPECT_EQ(factors, (std::vector<double>{0.5, 2.0})); // of the size as run, so --size scales them
    const auto fly = std::find_if(f.scenarios.begin(), f.scenarios.end(), [](auto& s) { return s.group == "flythrough"; });
    ASSERT_NE(fly, f.scenarios.end());
    EXPECT_EQ(fly->views.size(), 5u);
    // The scene a new user opened first before the forest (issue 17), under every level and auto.
    const auto def = std::find_if(f.scenarios.begin(), f.scenarios.end(), [](auto& s) { return s.group == "default"; });
    ASSERT_NE(def, f.scenarios.end());
    EXPECT_EQ(def->sceneFile.filename(), "small_forest_default.json");
    for (const char* p : {"level0", "level1", "level2", "level3", "auto"})
        EXPECT_NE(std::find(def->policies.begin(), def->policies.end(), p), def->policies.end()) << p;
    // The default forest (issue 17), its own group: auto against level 4 at the scene's own
    // limits; level 0 and its reference skipped by the estimate (levels 2 and 3 take hours).
    const auto forest = std::find_if(f.scenarios.begin(), f.scenarios.end(), [](auto& s) { return s.name == "default forest"; });
    ASSERT_NE(forest, f.scenarios.end());
    EXPECT_EQ(forest->group, "forest");
    EXPECT_EQ(forest->sceneFile.filename(), "default.json");
    EXPECT_EQ(forest->referenceLevel, "0");
    EXPECT_EQ(forest->policies, (std::vector<std::string>{"level0", "level4", "auto"}));
    const scene::Scene forestScene = scene::loadScene(forest->sceneFile);
    EXPECT_EQ(forest->lim2World, forestScene.lod.lim2World);
    EXPECT_EQ(forest->lim3World, forestScene.lod.lim3World);
}

TEST(BenchCpu, SpeciesGroupHasEachTreeTheStandsAndTheFixedLevelsItCanAfford) {
    Suite f = fullSuite(kAssets, 2, nullptr, 1);
    filterScenarios(f, "species");
    ASSERT_EQ(f.scenarios.size(), 4u);
    const scene::Scene def = scene::loadScene(kAssets / "scenes" / "default.json");
    // Issue #17: auto against every fixed level it can be checked against. The lone trees at
    // the bench's reference samples (0: the suite's), the stands at 4 (a 100-tree level 0 is
    // minutes a frame) without level 1 (as many strips as level 0 has needles), the 10 000-tree
    // stand against level 4 only (levels 2 and 3 take hours a frame there).
    const std::vector<std::vector<std::string>> policies = {
        {"level0", "level1", "level2", "level3", "level4", "auto"},
        {"level0", "level1", "level2", "level3", "level4", "auto"},
        {"level0", "level2", "level3", "level4", "auto"},
        {"level0", "level4", "auto"}};
    for (std::size_t i = 0; i < f.scenarios.size(); ++i) {
        const Scenario& s = f.scenarios[i];
        EXPECT_EQ(s.policies, policies[i]) << s.name;
        const int spp = i < 2 ? f.referenceSpp : 4;
        EXPECT_EQ(s.referenceSpp, i < 2 ? 0 : 4) << s.name;
        // Its level-0 work: the reference samples, the level0 policy's warm-up and timed
        // frames, and its one-sample image, for the one view (its model image is the reference).
        EXPECT_EQ(level0SamplesPerPixel(f, s), spp + f.warmupFrames + f.timedFrames + 1) << s.name;
    }
    const Scenario& stand = f.scenarios.back();
    EXPECT_EQ(stand.sceneFile.filename(), "forest_stand.json");
    EXPECT_EQ(scene::loadScene(stand.sceneFile).forest.count, 10000);
    // At the default scene's limits (the same stand from nearby, level 4 from above).
    EXPECT_EQ(stand.lim2World, def.lod.lim2World);
    EXPECT_EQ(stand.lim3World, def.lod.lim3World);
    EXPECT_EQ(f.maxLevel0Seconds, 600);
    // A scenario without level 0 costs only its references.
    Scenario autoOnly = stand;
    autoOnly.policies = {"auto"};
    EXPECT_EQ(level0SamplesPerPixel(f, autoOnly), 4);
}

TEST(BenchCpu, FlythroughSamplesThePathEndsAndFallsBackWithoutAFile) {
    bool fromFile = true;
    const auto builtin = flythroughViews(kAssets / "paths" / "no_such_path.json", 3, &fromFile);
    EXPECT_FALSE(fromFile);
    ASSERT_EQ(builtin.size(), 3u);
    EXPECT_EQ(builtin.front().camera.eye, glm::vec3(0, 90, 230));
    const auto recorded = flythroughViews(kAssets / "paths" / "paper_5_2_204_trees_flythrough.json", 4, &fromFile);
    EXPECT_TRUE(fromFile);
    EXPECT_EQ(recorded.front().camera.eye, glm::vec3(0, 90, 230)); // its first keyframe
    EXPECT_NE(recorded.back().camera.eye, recorded.front().camera.eye);
}

TEST(BenchCpu, LookAwayKeepsTheEyeAndFacesAwayFromTheTarget) {
    const scene::Scene s = scene::loadScene(kAssets / "scenes" / "paper_5_2_204_trees.json");
    const auto c = viewCamera({"away", BenchView::Kind::LookAway, {}, {}}, s);
    EXPECT_EQ(c.eye, s.camera.eye);
    const glm::vec3 toTarget = s.camera.target - s.camera.eye, look = c.target - c.eye;
    EXPECT_LT(toTarget.x * look.x + toTarget.z * look.z, 0); // horizontally opposite
    EXPECT_GT(look.y, 0);                                    // above the horizon
}

TEST(BenchCpu, FilterKeepsGroupsAndNamesAndRejectsUnknown) {
    Suite f = fullSuite(kAssets);
    filterScenarios(f, "5.1,204 trees looking away");
    EXPECT_EQ(f.scenarios.size(), 8u);
    Suite g = fullSuite(kAssets);
    try {
        filterScenarios(g, "5.3");
        FAIL() << "no InputError";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("--only"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("5.3"), std::string::npos) << e.what();
    }
}

TEST(BenchCpu, ReferenceKeyChangesWithEveryInputAndOnlyThen) {
    const scene::Scene s = scene::loadScene(kAssets / "scenes" / "paper_5_2_36_trees.json");
    render::CameraView c;
    c.eye = {1, 2, 3};
    const std::string k = referenceKey(s, c, 320, 180, 16, "llvmpipe");
    EXPECT_EQ(k, referenceKey(s, c, 320, 180, 16, "llvmpipe"));
    EXPECT_NE(k, referenceKey(s, c, 321, 180, 16, "llvmpipe"));
    EXPECT_NE(k, referenceKey(s, c, 320, 181, 16, "llvmpipe"));
    EXPECT_NE(k, referenceKey(s, c, 320, 180, 17, "llvmpipe"));
    EXPECT_NE(k, referenceKey(s, c, 320, 180, 16, "NVIDIA"));
    render::CameraView c2 = c;
    c2.eye.x = std::nextafter(1.0f, 2.0f); // one ulp: still another camera
    EXPECT_NE(k, referenceKey(s, c2, 320, 180, 16, "llvmpipe"));
    c2 = c;
    c2.fovYDegrees = 46;
    EXPECT_NE(k, referenceKey(s, c2, 320, 180, 16, "llvmpipe"));
    scene::Scene s2 = s;
    s2.contentHash = "0";
    EXPECT_NE(k, referenceKey(s2, c, 320, 180, 16, "llvmpipe"));
    EXPECT_NE(k.find("grammar simple_pine.lsys"), std::string::npos) << k;
    // A reference drawn at another level (the default forest's level 2) is another image.
    const std::string k2 = referenceKey(s, c, 320, 180, 16, "llvmpipe", "2");
    EXPECT_NE(k, k2);
    EXPECT_EQ(k2, referenceKey(s, c, 320, 180, 16, "llvmpipe", "2"));
    EXPECT_NE(k2, referenceKey(s, c, 320, 180, 16, "llvmpipe", "3"));
    EXPECT_EQ(k, referenceKey(s, c, 320, 180, 16, "llvmpipe", "0"));
}

TEST(BenchCpu, ReferenceCacheRendersOnceThenReadsTheSameHalfFloats) {
    const auto dir = tempDir("cache");
    ReferenceCache cache(dir / "cache");
    int renders = 0;
    auto make = [&] {
        ++renders;
        image::LinearImage img;
        img.width = 4;
        img.height = 3;
        img.rgba.resize(48);
        for (std::size_t i = 0; i < img.rgba.size(); ++i) img.rgba[i] = 0.1f + 0.013f * static_cast<float>(i);
        return img;
    };
    bool cached = true;
    const image::LinearImage a = cache.get("key one", make, &cached);
    EXPECT_FALSE(cached);
    const image::LinearImage b = cache.get("key one", make, &cached);
    EXPECT_TRUE(cached);
    EXPECT_EQ(renders, 1);
    EXPECT_EQ(a.rgba, b.rgba); // the first result is the read-back file too
    const image::LinearImage fresh = make();
    for (std::size_t i = 0; i < a.rgba.size(); ++i) EXPECT_NEAR(a.rgba[i], fresh.rgba[i], 1e-3f); // half float
    cache.get("key two", make, &cached);
    EXPECT_FALSE(cached);
    EXPECT_EQ(renders, 3);
    // A file whose stored key differs (a hash collision, simulated) is rendered afresh.
    std::filesystem::copy_file(cache.pathFor("key two"), cache.pathFor("key three"));
    cache.get("key three", make, &cached);
    EXPECT_FALSE(cached);
    EXPECT_EQ(cache.hits(), 1u);
    EXPECT_EQ(cache.misses(), 3u);
}

TEST(BenchCpu, ResultsJsonCsvAndTableAgree) {
    Record a;
    a.scenario = "5.2 36 trees";
    a.group = "5.2";
    a.policy = "level0";
    a.level = "0";
    a.width = 320;
    a.height = 180;
    a.trees = 36;
    a.frameMsMedian = 200;
    a.frameMsP95 = 220;
    a.gpuMsMedian = NAN;
    a.gpuMsNullReason = "llvmpipe (a software rasteriser) takes GL_TIMESTAMP when a command is submitted";
    a.fragmentsMedian = 12345;
    a.imageRmse = 0.05;
    a.imagePsnrDb = 26;
    a.imageSsim = 0.9;
    a.treeRmse = 0.2;
    a.treePsnrDb = 14;
    a.treeSsim = 0.5;
    a.treeSignalError = 0.1;
    a.alphaRmse = NAN;
    a.alphaNullReason = "the reference is opaque at every pixel";
    a.flicker = 0.03;
    a.flickerReference = 0.01;
    a.flickerExcess = 0.02;
    a.paperSeconds = 85;
    Record b = a;
    b.policy = "auto";
    b.level = "auto";
    b.frameMsMedian = 50;
    b.lodDrawn = true;
    b.flickerExcess = 0.004;
    std::vector<Record> rs = {a, b};
    computeLevel0Ratios(rs);
    EXPECT_DOUBLE_EQ(rs[0].speedupVsLevel0, 1.0);
    EXPECT_DOUBLE_EQ(rs[1].speedupVsLevel0, 4.0);
    EXPECT_DOUBLE_EQ(rs[0].flickerExcessVsLevel0, 1.0);
    EXPECT_DOUBLE_EQ(rs[1].flickerExcessVsLevel0, 0.2);
    const nlohmann::json j = toJson(rs[1]);
    EXPECT_TRUE(j.at("gpu_ms_median").is_null()); // NaN -> null, with the reason beside it
    EXPECT_NE(j.at("gpu_ms_null_reason").get<std::string>().find("llvmpipe"), std::string::npos);
    EXPECT_TRUE(j.at("alpha_error").is_null());
    EXPECT_FALSE(j.at("alpha_error_null_reason").get<std::string>().empty());
    EXPECT_DOUBLE_EQ(j.at("tree_signal_error").get<double>(), 0.1);
    EXPECT_DOUBLE_EQ(j.at("flicker_excess_vs_level0").get<double>(), 0.2);
    std::vector<Record> calm = rs;
    calm[0].flickerExcess = -0.001; // level 0 under the reference: no ratio
    computeLevel0Ratios(calm);
    EXPECT_TRUE(std::isnan(calm[1].flickerExcessVsLevel0));
    Record measured = b;
    measured.gpuMsNullReason.clear();
    measured.gpuMsMedian = 3.5;
    EXPECT_TRUE(toJson(measured).at("gpu_ms_null_reason").is_null());
    EXPECT_DOUBLE_EQ(j.at("speedup_vs_level0").get<double>(), 4.0);
    // Every JSON key is a CSV column and the reverse.
    std::set<std::string> keys, cols(csvColumns().begin(), csvColumns().end());
    for (const auto& item : j.items()) keys.insert(item.key());
    EXPECT_EQ(keys, cols);
    for (const char* k : {"scenario", "policy", "width", "height", "trees", "frame_ms_median", "frame_ms_p95",
                          "gpu_ms_median", "gpu_ms_null_reason", "tree_coverage", "tree_rmse", "tree_psnr_db",
                          "tree_ssim", "tree_signal_error", "alpha_error", "alpha_error_null_reason", "image_rmse",
                          "image_psnr_db", "image_ssim", "flicker", "flicker_reference", "flicker_excess",
                          "flicker_excess_vs_level0", "speedup_vs_level0"})
        EXPECT_TRUE(keys.count(k)) << k;
    const std::string csv = toCsv(rs);
    EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 3);
    EXPECT_NE(csv.find("\"5.2 36 trees\",\"5.2\",\"auto\""), std::string::npos) << csv;
    const auto lines = headlineLines(rs);
    ASSERT_EQ(lines.size(), 1u);
    EXPECT_NE(lines[0].find("= 4.00x"), std::string::npos) << lines[0];
    const std::string table = markdownTable(rs);
    EXPECT_NE(table.find("| 85 |"), std::string::npos);
    EXPECT_NE(table.find("| +10.0 % |"), std::string::npos) << table;       // the tree signal
    EXPECT_NE(table.find("| 0.0040 (0.20) |"), std::string::npos) << table; // flicker, x level 0's
    EXPECT_NE(table.find("GPU ms n/a: llvmpipe"), std::string::npos) << table; // the reason, once
    EXPECT_EQ(table.find("GPU ms n/a", table.find("GPU ms n/a") + 1), std::string::npos) << table;
    // An auto record that drew trees, all at level 0, says so; one whose trees were all
    // culled does not (nothing was drawn at any level).
    std::vector<Record> flat = rs;
    flat[1].lodDrawn = false;
    flat[1].treesPerLevelMean[0] = 36;
    EXPECT_NE(headlineLines(flat)[0].find("no LOD"), std::string::npos);
    flat[1].treesPerLevelMean[0] = 0;
    EXPECT_EQ(headlineLines(flat)[0].find("no LOD"), std::string::npos);
    BenchResults res;
    res.records = rs;
    const auto dir = tempDir("results");
    writeResults(dir, res);
    const nlohmann::json back = nlohmann::json::parse(std::ifstream(dir / "results.json"));
    EXPECT_EQ(back.at("records").size(), 2u);
    EXPECT_EQ(back.at("headline").size(), 1u);
}

namespace {

Record paretoRecord(const std::string& scenario, const std::string& policy, double ms, double modelRmse,
                    double treeRmse) {
    Record r;
    r.scenario = scenario;
    r.group = "5.2";
    r.policy = policy;
    r.level = policy.rfind("level", 0) == 0 ? policy.substr(5) : "auto";
    r.frameMsMedian = ms;
    r.treeModelRmseBlock = modelRmse;
    r.treeRmse = treeRmse;
    r.referenceSpp = 16;
    // Trees per level: a fixed level draws its 10 trees at its level, auto mixes 2 and 4 (so
    // that no fixed level draws what auto draws unless a test says so).
    if (r.level == "auto") r.treesPerLevelMean[2] = 5, r.treesLevel4Mean = 5;
    else if (r.level == "4") r.treesLevel4Mean = 10;
    else r.treesPerLevelMean[std::stoi(r.level)] = 10;
    return r;
}

// Brute force of the definition: `p` is dominated when some fixed level of its scenario is
// faster by more than the tolerance and at most as wrong.
bool dominatedBruteForce(const std::vector<Record>& rs, const Record& p, bool model, double tol) {
    const double e = model ? p.treeModelRmseBlock : p.treeRmse;
    for (const Record& r : rs) {
        if (r.scenario != p.scenario || r.level == "auto") continue;
        const double f = model ? r.treeModelRmseBlock : r.treeRmse;
        if (std::isfinite(f) && std::isfinite(r.frameMsMedian) && r.frameMsMedian * (1 + tol) < p.frameMsMedian && f <= e)
            return true;
    }
    return false;
}

} // namespace

TEST(BenchCpu, ParetoCheckFindsTheFixedLevelThatDominatesAuto) {
    // Scenario A: level 2 is faster than auto and as accurate on the model error, though not on
    // the 1-spp RMSE (which every 1-spp policy shares): auto is dominated, by level 2 only.
    std::vector<Record> rs = {
        paretoRecord("A", "level0", 900, 0.0, 0.130), paretoRecord("A", "level2", 40, 0.010, 0.047),
        paretoRecord("A", "level3", 55, 0.015, 0.046), paretoRecord("A", "auto", 60, 0.010, 0.046),
        // B: auto is the fastest; level 3 is more accurate but slower: on the front.
        paretoRecord("B", "level2", 80, 0.020, 0.05), paretoRecord("B", "level3", 120, 0.012, 0.05),
        paretoRecord("B", "auto", 50, 0.018, 0.05), paretoRecord("B", "auto_lim_x2", 70, 0.025, 0.05),
        // C: level 4 draws what auto draws, 5 % faster (noise): within the tolerance, not dominating;
        // a fixed level without a model error is left out of a model-error comparison.
        paretoRecord("C", "level4", 95, 0.030, 0.06), paretoRecord("C", "level3", 20, NAN, 0.01),
        paretoRecord("C", "auto", 100, 0.030, 0.06),
        // D: no model error anywhere: the 1-spp tree RMSE decides; E: no fixed level at all.
        paretoRecord("D", "level3", 10, NAN, 0.05), paretoRecord("D", "auto", 30, NAN, 0.06),
        paretoRecord("E", "auto", 30, 0.01, 0.06),
        // F, G: no reference (errors null): by time alone. F: level 4 slower, on the front
        // whatever the errors; G: level 4 faster, no verdict.
        paretoRecord("F", "level4", 200, NAN, NAN), paretoRecord("F", "auto", 100, NAN, NAN),
        paretoRecord("G", "level4", 50, NAN, NAN), paretoRecord("G", "auto", 100, NAN, NAN),
    };
    const std::vector<ParetoVerdict> v = paretoVerdicts(rs);
    ASSERT_EQ(v.size(), 8u); // one per auto policy
    // A
    EXPECT_EQ(v[0].scenario, "A");
    EXPECT_EQ(v[0].metric, "tree_model_rmse_4x4");
    EXPECT_EQ(v[0].reference, "level 0 at 16 spp");
    EXPECT_FALSE(v[0].onFront());
    ASSERT_EQ(v[0].dominatedBy().size(), 1u);
    EXPECT_EQ(v[0].dominatedBy()[0]->policy, "level2");
    EXPECT_DOUBLE_EQ(v[0].dominatedBy()[0]->speedup, 60.0 / 40.0);
    EXPECT_DOUBLE_EQ(v[0].dominatedBy()[0]->errorRatio, 1.0);
    EXPECT_NE(describe(v[0]).find("dominated by level2: 1.50x faster at 1x the error"), std::string::npos)
        << describe(v[0]);
    // B: auto on the front; so is its variant auto_lim_x2 (70 ms): both fixed levels are slower.
    EXPECT_TRUE(v[1].onFront()) << describe(v[1]);
    EXPECT_EQ(v[1].fixedLevels.size(), 2u);
    EXPECT_NE(describe(v[1]).find("on the front"), std::string::npos);
    EXPECT_EQ(v[2].policy, "auto_lim_x2");
    EXPECT_TRUE(v[2].onFront());
    // C: within the time tolerance, and level 3's missing model error keeps it out.
    EXPECT_TRUE(v[3].onFront()) << describe(v[3]);
    ASSERT_EQ(v[3].fixedLevels.size(), 1u);
    EXPECT_EQ(v[3].fixedLevels[0].policy, "level4");
    EXPECT_FALSE(paretoVerdicts(rs, 0.01)[3].onFront()); // a tighter tolerance: level 4 dominates
    // D: the 1-spp RMSE, level 3 faster and more accurate.
    EXPECT_EQ(v[4].metric, "tree_rmse");
    EXPECT_FALSE(v[4].onFront());
    // E: no verdict, with the reason.
    EXPECT_FALSE(v[5].onFront());
    EXPECT_FALSE(v[5].noVerdictReason.empty());
    EXPECT_NE(describe(v[5]).find("no verdict"), std::string::npos);
    EXPECT_TRUE(v[6].timeOnly);
    EXPECT_EQ(v[6].metric, "frame time only");
    EXPECT_EQ(v[6].reference, "none");
    EXPECT_TRUE(v[6].onFront()) << describe(v[6]);
    EXPECT_NE(describe(v[6]).find("on the front by time alone"), std::string::npos) << describe(v[6]);
    EXPECT_TRUE(v[7].timeOnly);
    EXPECT_FALSE(v[7].onFront());
    EXPECT_NE(v[7].noVerdictReason.find("level4 2.00x faster"), std::string::npos) << v[7].noVerdictReason;
    // Against the definition on random records (both metrics, several tolerances).
    Rng rng(17);
    for (int trial = 0; trial < 200; ++trial) {
        std::vector<Record> random;
        const bool model = trial % 2 == 0;
        for (const char* p : {"level0", "level1", "level2", "level3", "level4", "auto"}) {
            const double e = rng.uniform(0.0, 0.1);
            random.push_back(paretoRecord("R", p, rng.uniform(1.0, 100.0), model ? e : NAN, model ? 0.05 : e));
        }
        const double tol = rng.uniform(0.0, 0.3);
        const auto rv = paretoVerdicts(random, tol);
        ASSERT_EQ(rv.size(), 1u);
        EXPECT_EQ(rv[0].onFront(), !dominatedBruteForce(random, random.back(), model, tol)) << trial;
        EXPECT_EQ(rv[0].fixedLevels.size(), 5u);
    }
    // A fixed level drawing the same trees at the same levels as auto, to the same error, is the
    // same work: faster by noise, it does not dominate; with other trees per level it does.
    std::vector<Record> same = {paretoRecord("S", "level2", 60, 0.02, 0.05), paretoRecord("S", "auto", 100, 0.02, 0.05)};
    same[1].treesPerLevelMean[2] = 10; // as level 2's
    same[1].treesLevel4Mean = 0;
    EXPECT_TRUE(paretoVerdicts(same)[0].fixedLevels.at(0).sameDraw);
    EXPECT_TRUE(paretoVerdicts(same)[0].onFront()) << describe(paretoVerdicts(same)[0]);
    EXPECT_NE(describe(paretoVerdicts(same)[0]).find("draws the same trees"), std::string::npos);
    same[1].treeModelRmseBlock = 0.02 * (1 + 5e-4); // within 0.1 %: still the same draw
    EXPECT_TRUE(paretoVerdicts(same)[0].onFront());
    same[1].treeModelRmseBlock = 0.02 * (1 + 2e-3); // not within: level 2 is more accurate and faster
    EXPECT_FALSE(paretoVerdicts(same)[0].onFront());
    same[1].treeModelRmseBlock = 0.02;
    same[1].treesPerLevelMean[2] = 9;
    same[1].treesPerLevelMean[3] = 1;
    EXPECT_FALSE(paretoVerdicts(same)[0].onFront());
    // Without errors (no reference) the same draw is still the same image: level 4 faster by
    // noise than an auto that drew every tree at level 4 (the default forest) leaves auto on the
    // front by time; one tree at level 2 in auto, and there is no verdict again.
    std::vector<Record> forest = {paretoRecord("T", "level4", 50, NAN, NAN), paretoRecord("T", "auto", 100, NAN, NAN)};
    forest[1].treesPerLevelMean[2] = 0;
    forest[1].treesLevel4Mean = 10;
    ASSERT_TRUE(paretoVerdicts(forest)[0].timeOnly);
    EXPECT_TRUE(paretoVerdicts(forest)[0].onFront()) << describe(paretoVerdicts(forest)[0]);
    EXPECT_TRUE(paretoVerdicts(forest)[0].fixedLevels.at(0).sameDraw);
    EXPECT_NE(describe(paretoVerdicts(forest)[0]).find("draws the same trees"), std::string::npos);
    forest[1].treesPerLevelMean[2] = 1;
    forest[1].treesLevel4Mean = 9;
    EXPECT_FALSE(paretoVerdicts(forest)[0].onFront());
    EXPECT_NE(paretoVerdicts(forest)[0].noVerdictReason.find("level4 2.00x faster"), std::string::npos);
    // In results.json and the Markdown table.
    BenchResults res;
    res.records = rs;
    const nlohmann::json j = toJson(res);
    ASSERT_EQ(j.at("pareto").size(), 8u);
    EXPECT_EQ(j.at("pareto")[0].at("on_front"), false);
    EXPECT_EQ(j.at("pareto")[0].at("dominated_by")[0], "level2");
    EXPECT_EQ(j.at("pareto")[1].at("on_front"), true);
    EXPECT_TRUE(j.at("pareto")[5].at("on_front").is_null());
    const std::string table = markdownTable(rs);
    EXPECT_NE(table.find("| A | auto | tree_model_rmse_4x4 (level 0 at 16 spp) | 60.0 | 0.0100 | dominated by level2"),
              std::string::npos)
        << table;
}

TEST(BenchCpu, ScalingLinesGiveRatios) {
    std::vector<Record> rs;
    for (auto [trees, ms] : {std::pair{36, 100.0}, {204, 500.0}, {1000, 2400.0}}) {
        Record r;
        r.scenario = std::to_string(trees);
        r.group = trees == 1000 ? "large" : "5.2";
        r.policy = "level0";
        r.trees = static_cast<std::size_t>(trees);
        r.frameMsMedian = ms;
        rs.push_back(r);
    }
    const auto lines = scalingLines(rs);
    ASSERT_EQ(lines.size(), 1u);
    EXPECT_NE(lines[0].find("trees x27.8 -> time x24.00"), std::string::npos) << lines[0];
}

namespace {

image::LinearImage blankImage(int w, int h, glm::vec4 c) {
    image::LinearImage img;
    img.width = w;
    img.height = h;
    img.rgba.resize(static_cast<std::size_t>(w) * h * 4);
    for (std::size_t p = 0; p < img.rgba.size() / 4; ++p)
        for (int k = 0; k < 4; ++k) img.rgba[p * 4 + k] = c[k];
    return img;
}

void setPixel(image::LinearImage& img, int x, int y, glm::vec4 c) {
    float* p = &img.rgba[(static_cast<std::size_t>(y) * img.width + x) * 4];
    for (int k = 0; k < 4; ++k) p[k] = c[k];
}

glm::vec4 pixelOf(const image::LinearImage& img, int x, int y) {
    const float* p = img.pixel(x, y);
    return {p[0], p[1], p[2], p[3]};
}

// A background of random terrain-like colours and, over it, a tree of colour `tree` whose
// coverage at pixel (x, y) is coverage(x, y) (0 outside the tree): what the reference and the
// reference without trees are, in the bench's scenes.
struct TreePicture {
    image::LinearImage withTrees, withoutTrees;
};

TreePicture treePicture(int w, int h, std::uint64_t seed, glm::vec3 tree, const std::function<float(int, int)>& coverage) {
    Rng rng(seed);
    TreePicture t{blankImage(w, h, {0, 0, 0, 1}), blankImage(w, h, {0, 0, 0, 1})};
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const glm::vec3 bg(rng.uniform(0.2, 0.6), rng.uniform(0.3, 0.7), rng.uniform(0.4, 0.9));
            const float a = coverage(x, y);
            setPixel(t.withoutTrees, x, y, {bg, 1});
            setPixel(t.withTrees, x, y, {glm::mix(bg, tree, a), 1});
        }
    return t;
}

// SSIM at one pixel straight from its definition (Wang et al. 2004, with image_diff's
// window: a Gaussian of sigma 1.5 over 11x11, clamped at the borders, normalised), not
// through separable blurs.
double ssimAtPixel(const std::vector<float>& a, const std::vector<float>& b, int w, int h, int px, int py) {
    double wsum = 0, ma = 0, mb = 0, aa = 0, bb = 0, ab = 0;
    for (int dy = -5; dy <= 5; ++dy)
        for (int dx = -5; dx <= 5; ++dx) {
            const double wt = std::exp(-(dx * dx) / 4.5) * std::exp(-(dy * dy) / 4.5);
            const std::size_t i = static_cast<std::size_t>(std::clamp(py + dy, 0, h - 1)) * w + std::clamp(px + dx, 0, w - 1);
            wsum += wt;
            ma += wt * a[i];
            mb += wt * b[i];
            aa += wt * a[i] * a[i];
            bb += wt * b[i] * b[i];
            ab += wt * a[i] * b[i];
        }
    ma /= wsum, mb /= wsum, aa /= wsum, bb /= wsum, ab /= wsum;
    const double c1 = 1e-4, c2 = 9e-4;
    return ((2 * ma * mb + c1) * (2 * (ab - ma * mb) + c2)) / ((ma * ma + mb * mb + c1) * (aa - ma * ma + bb - mb * mb + c2));
}

} // namespace

TEST(BenchCpu, TreeMaskIsWhereTheTreesChangeTheReference) {
    // A disc of radius 6 around (16, 10), full inside, and one pixel a single needle sample
    // of a 16-sample reference touches (coverage 1/16).
    auto coverage = [](int x, int y) -> float {
        if (x == 2 && y == 2) return 1.0f / 16;
        return (x - 16) * (x - 16) + (y - 10) * (y - 10) <= 36 ? 1.0f : 0.0f;
    };
    const TreePicture t = treePicture(32, 20, 3, {0.05f, 0.12f, 0.03f}, coverage);
    const TreeMask m = treeMask(t.withTrees, t.withoutTrees);
    std::size_t expected = 0;
    for (int y = 0; y < 20; ++y)
        for (int x = 0; x < 32; ++x) {
            expected += coverage(x, y) > 0;
            EXPECT_EQ(m.covered[static_cast<std::size_t>(y) * 32 + x] == 1, coverage(x, y) > 0) << x << "," << y;
        }
    EXPECT_EQ(m.count, expected);
    EXPECT_DOUBLE_EQ(m.fraction(), double(expected) / (32 * 20));
    // The union of two frames' masks.
    const TreePicture shifted = treePicture(32, 20, 3, {0.05f, 0.12f, 0.03f}, [&](int x, int y) { return coverage(x - 3, y); });
    const TreeMask u = maskUnion(m, treeMask(shifted.withTrees, shifted.withoutTrees));
    std::size_t either = 0;
    for (int y = 0; y < 20; ++y)
        for (int x = 0; x < 32; ++x) either += coverage(x, y) > 0 || coverage(x - 3, y) > 0;
    EXPECT_EQ(u.count, either);
    EXPECT_THROW(treeMask(t.withTrees, blankImage(31, 20, {0, 0, 0, 1})), InputError);
}

TEST(BenchCpu, TreeErrorsMatchTheirDefinitionsOnTheMaskOnly) {
    auto disc = [](int x, int y) -> float { return (x - 20) * (x - 20) + (y - 12) * (y - 12) <= 64 ? 1.0f : 0.0f; };
    const TreePicture ref = treePicture(40, 24, 5, {0.05f, 0.12f, 0.03f}, disc);
    // The policy's frame: the same background, the tree a little lighter, plus noise off the
    // trees that must not count in the tree errors (it does in the whole-image ones).
    image::LinearImage img = ref.withTrees;
    Rng rng(9);
    for (int y = 0; y < 24; ++y)
        for (int x = 0; x < 40; ++x) {
            glm::vec4 c = pixelOf(img, x, y);
            if (disc(x, y) > 0) c += glm::vec4(0.02f, 0.03f, 0.01f, 0) * static_cast<float>(rng.uniform(0.5, 1.5));
            else if (x < 4) c += glm::vec4(0.3f, 0.3f, 0.3f, 0);
            setPixel(img, x, y, c);
        }
    const TreeMask m = treeMask(ref.withTrees, ref.withoutTrees);
    const TreeErrorSums e = treeErrorSums(img, ref.withoutTrees, ref.withTrees, ref.withoutTrees, m);
    // Brute force over the mask.
    const auto la = image::encodedLumaOf(img), lb = image::encodedLumaOf(ref.withTrees);
    double sq = 0, ssimSum = 0, sigImg = 0, sigRef = 0;
    std::size_t n = 0;
    for (int y = 0; y < 24; ++y)
        for (int x = 0; x < 40; ++x) {
            const glm::vec4 a = pixelOf(img, x, y), b = pixelOf(ref.withTrees, x, y), g = pixelOf(ref.withoutTrees, x, y);
            auto luma = [](glm::vec4 c) { return 0.2126 * c.r + 0.7152 * c.g + 0.0722 * c.b; };
            sigImg += luma(a) - luma(g); // over the whole frame (spill outside the mask counts)
            sigRef += luma(b) - luma(g);
            if (disc(x, y) == 0) continue;
            for (int k = 0; k < 3; ++k) sq += double(a[k] - b[k]) * (a[k] - b[k]);
            ssimSum += ssimAtPixel(la, lb, 40, 24, x, y);
            ++n;
        }
    EXPECT_EQ(e.pixels, n);
    EXPECT_NEAR(e.rmse(), std::sqrt(sq / (3.0 * n)), 1e-9);
    EXPECT_NEAR(e.psnrDb(), 20 * std::log10(1 / std::sqrt(sq / (3.0 * n))), 1e-6);
    EXPECT_NEAR(e.meanSsim(), ssimSum / n, 1e-5);
    EXPECT_LT(e.meanSsim(), 0.999);
    EXPECT_NEAR(e.signalError(), sigImg / sigRef - 1, 1e-9);
    // The noise off the trees is in the whole-image RMSE only.
    const image::DiffResult whole = image::diffImages(img, ref.withTrees, image::DiffThresholds{});
    EXPECT_GT(whole.rmse, e.rmse());
    EXPECT_DOUBLE_EQ(e.alphaRmse(), 0.0);
    // Pooling two views: the sums add, the ratios are of the pooled sums.
    TreeErrorSums pooled = e;
    pooled += e;
    EXPECT_NEAR(pooled.rmse(), e.rmse(), 1e-12);
    EXPECT_NEAR(pooled.signalError(), e.signalError(), 1e-12);
    // The same image: no error, PSNR infinite, SSIM 1.
    const TreeErrorSums same = treeErrorSums(ref.withTrees, ref.withoutTrees, ref.withTrees, ref.withoutTrees, m);
    EXPECT_EQ(same.rmse(), 0.0);
    EXPECT_TRUE(std::isinf(same.psnrDb()));
    EXPECT_NEAR(same.meanSsim(), 1.0, 1e-6);
    EXPECT_EQ(same.signalError(), 0.0);
}

TEST(BenchCpu, TreeSignalErrorIsTheCoverageRatioOverAnyBackground) {
    // Over one tree colour and any background, luma(mix(bg, tree, a)) - luma(bg) is linear in
    // a: a level whose coverage is 1.1x the reference's everywhere has signal error +10 %,
    // over its own background that differs from the reference's.
    auto cov = [](int x, int y) -> float { return (x % 7 + y % 5) / 12.0f * (x > 3 && x < 20); };
    const glm::vec3 tree(0.04f, 0.1f, 0.02f);
    const TreePicture ref = treePicture(24, 16, 11, tree, cov);
    const TreePicture level = treePicture(24, 16, 12, tree, [&](int x, int y) { return 1.1f * cov(x, y); });
    const TreeMask m = treeMask(ref.withTrees, ref.withoutTrees);
    const TreeErrorSums e = treeErrorSums(level.withTrees, level.withoutTrees, ref.withTrees, ref.withoutTrees, m);
    // Another background: the ratio holds only to the spread of the backgrounds' lumas.
    EXPECT_GT(e.signalError(), 0.0);
    const TreePicture sameBackground = treePicture(24, 16, 11, tree, [&](int x, int y) { return 1.1f * cov(x, y); });
    const TreeErrorSums exact = treeErrorSums(sameBackground.withTrees, sameBackground.withoutTrees, ref.withTrees,
                                              ref.withoutTrees, m);
    EXPECT_NEAR(exact.signalError(), 0.1, 1e-5);
    // No tree in the reference: no ratio.
    const TreeErrorSums none = treeErrorSums(ref.withoutTrees, ref.withoutTrees, ref.withoutTrees, ref.withoutTrees,
                                             treeMask(ref.withoutTrees, ref.withoutTrees));
    EXPECT_TRUE(std::isnan(none.signalError()));
    EXPECT_TRUE(std::isnan(none.rmse()));
}

TEST(BenchCpu, BlockAverageAndBlockMaskMatchTheirDefinitions) {
    // 10x7 in blocks of 4: 3x2 blocks, the last column and row partial.
    Rng rng(5);
    image::LinearImage img = blankImage(10, 7, {0, 0, 0, 1});
    for (float& v : img.rgba) v = static_cast<float>(rng.uniform(0.0, 1.0));
    const image::LinearImage b = blockAverage(img, 4);
    ASSERT_EQ(b.width, 3);
    ASSERT_EQ(b.height, 2);
    for (int by = 0; by < 2; ++by)
        for (int bx = 0; bx < 3; ++bx)
            for (int c = 0; c < 4; ++c) {
                double sum = 0;
                int n = 0;
                for (int y = 0; y < 7; ++y)
                    for (int x = 0; x < 10; ++x)
                        if (x / 4 == bx && y / 4 == by) sum += img.pixel(x, y)[c], ++n;
                EXPECT_NEAR(b.pixel(bx, by)[c], sum / n, 1e-6) << bx << "," << by << "," << c;
            }
    EXPECT_EQ(blockAverage(img, 1).rgba, img.rgba);
    TreeMask m;
    m.width = 10;
    m.height = 7;
    m.covered.assign(70, 0);
    m.covered[6 * 10 + 9] = 1; // the last pixel: the partial corner block
    m.covered[1 * 10 + 2] = 1; // block (0, 0)
    m.covered[2 * 10 + 3] = 1; // block (0, 0) again
    m.count = 3;
    const TreeMask bm = blockMask(m, 4);
    EXPECT_EQ(bm.count, 2u);
    EXPECT_EQ(bm.covered, (std::vector<unsigned char>{1, 0, 0, 0, 0, 1}));
    EXPECT_THROW(blockAverage(img, 0), InputError);
}

TEST(BenchCpu, FrameChangeIsTheMeanAbsoluteLumaChangeOnTheMask) {
    const image::LinearImage a = blankImage(8, 4, {0.2f, 0.2f, 0.2f, 1});
    image::LinearImage b = a;
    setPixel(b, 1, 1, {0.5f, 0.5f, 0.5f, 1});  // on the mask: +0.3
    setPixel(b, 2, 1, {0.0f, 0.1f, 0.0f, 1});  // on the mask: luma 0.07152 - 0.2
    setPixel(b, 7, 3, {1.0f, 1.0f, 1.0f, 1});  // off the mask
    TreeMask m;
    m.width = 8;
    m.height = 4;
    m.covered.assign(32, 0);
    m.covered[1 * 8 + 1] = m.covered[1 * 8 + 2] = m.covered[0] = 1;
    m.count = 3;
    EXPECT_NEAR(frameChangeSum(a, b, m), 0.3 + (0.2 - 0.07152), 1e-6);
    EXPECT_EQ(frameChangeSum(a, a, m), 0.0);
    EXPECT_NEAR(frameChangeSum(b, a, m), frameChangeSum(a, b, m), 1e-12);
}

TEST(BenchCpu, AlphaAndGpuTimeSayWhyTheyAreNull) {
    image::LinearImage opaque = blankImage(4, 4, {0.3f, 0.4f, 0.5f, 1});
    EXPECT_FALSE(alphaVaries(opaque));
    setPixel(opaque, 2, 2, {0.3f, 0.4f, 0.5f, 0.5f});
    EXPECT_TRUE(alphaVaries(opaque));
    const std::string lp = gpuTimeNullReason("llvmpipe (LLVM 15.0.6, 256 bits)", 0.02, 44.0);
    EXPECT_NE(lp.find("llvmpipe"), std::string::npos) << lp;
    EXPECT_NE(lp.find("0.02 ms for a 44 ms frame"), std::string::npos) << lp;
    EXPECT_FALSE(gpuTimeNullReason("softpipe", 1, 2).empty());
    EXPECT_EQ(gpuTimeNullReason("NVIDIA H100 PCIe/PCIe/SSE2", 3.2, 4.0), "");
    EXPECT_EQ(gpuTimeNullReason("NVIDIA H100 PCIe/PCIe/SSE2", 0.2, 4.0), ""); // CPU-bound frames exist
    EXPECT_NE(gpuTimeNullReason("NVIDIA H100 PCIe/PCIe/SSE2", 9.0, 4.0).find("exceeds"), std::string::npos);
    EXPECT_NE(gpuTimeNullReason("AMD Radeon", NAN, 4.0).find("no GL_TIMESTAMP"), std::string::npos);
}

TEST(BenchCpu, FlythroughFramesFollowThePathAtThirtyFramesASecond) {
    const auto pathFile = kAssets / "paths" / "paper_5_2_204_trees_flythrough.json";
    const viewer::CameraPath path = viewer::loadCameraPath(pathFile);
    const auto views = flythroughViews(pathFile, 3, nullptr, 4);
    ASSERT_EQ(views.size(), 3u);
    for (const BenchView& v : views) {
        ASSERT_EQ(v.following.size(), 3u) << v.name;
        // Each frame is the path at 1/30 s after the one before.
        const double t0 = std::stod(v.name.substr(v.name.find('=') + 1));
        for (std::size_t k = 0; k < v.following.size(); ++k) {
            const viewer::CameraPose p = path.sample(t0 + (k + 1) * kFrameSeconds);
            EXPECT_LT(glm::length(v.following[k].eye - p.eye), 1e-3f) << v.name << " frame " << k + 1;
        }
        EXPECT_GT(glm::length(v.following.back().eye - v.camera.eye), 0.1f) << v.name << ": the camera moves";
    }
    // The last pose starts early enough for its frames to move: the recorded path holds its
    // last pose from its second-to-last keyframe on.
    const double tLast = std::stod(views.back().name.substr(views.back().name.find('=') + 1));
    const double motionEnd = path.keyframes[path.keyframes.size() - 2].timeSeconds;
    ASSERT_EQ(path.keyframes.back().pose.eye, path.keyframes[path.keyframes.size() - 2].pose.eye);
    EXPECT_NEAR(tLast, motionEnd - 3 * kFrameSeconds, 1e-3);
    EXPECT_TRUE(flythroughViews(pathFile, 2).front().following.empty()); // default: still views
    // The quick suite's walking view: the scene camera, then one step of 1.4 m/s / 30.
    const Suite q = quickSuite(kAssets);
    const BenchView& walk = q.scenarios[1].views.at(0);
    ASSERT_EQ(walk.following.size(), 1u);
    const scene::Scene s = scene::loadScene(q.scenarios[1].sceneFile);
    const auto frames = viewFrames(walk, s);
    ASSERT_EQ(frames.size(), 2u);
    EXPECT_EQ(frames[0].eye, s.camera.eye);
    EXPECT_NEAR(glm::length(frames[1].eye - frames[0].eye), 1.4 / 30, 1e-5);
    const auto walked = walkFrames(frames[0], 3, 0.5f);
    EXPECT_NEAR(glm::length(walked[2].eye - walked[0].eye), 1.0, 1e-5);
    EXPECT_NEAR(glm::length(walked[2].target - walked[2].eye), glm::length(frames[0].target - frames[0].eye), 1e-3);
    EXPECT_NEAR(frames[1].nearWorld, s.camera.nearWorld, 1e-6); // the scene's planes
}

namespace {

// Three policies of one scenario and the time-vs-trees lines, as results.csv has them.
std::vector<Record> plotRecords() {
    std::vector<Record> rs;
    for (auto [policy, ms, err, signal, flicker] :
         {std::tuple{"level0", 200.0, 0.02, -0.01, 0.010}, {"auto", 40.0, 0.03, 0.08, 0.002},
          {"level3", 30.0, 0.2, 0.45, 0.006}, {"level2", 45.0, 0.25, 0.3, 0.004}}) {
        Record r;
        r.scenario = "fly-through 204 trees";
        r.group = "flythrough";
        r.policy = policy;
        r.trees = 204;
        r.width = 320;
        r.height = 180;
        r.frameMsMedian = ms;
        r.treeRmse = err;
        r.treeSignalError = signal;
        r.flickerExcess = flicker;
        rs.push_back(r);
    }
    // One policy per tree count: a line in time_vs_trees, no per-scenario plot (each figure
    // costs matplotlib about a second here).
    for (auto [trees, ms] : {std::pair{36, 90.0}, {204, 450.0}, {1000, 2100.0}}) {
        {
            const char* policy = "level0";
            Record r;
            r.scenario = std::to_string(trees) + " trees";
            r.group = trees == 1000 ? "large" : "5.2";
            r.policy = policy;
            r.trees = static_cast<std::size_t>(trees);
            r.width = 320;
            r.height = 180;
            r.frameMsMedian = ms;
            r.treeRmse = 0.05;
            rs.push_back(r);
        }
    }
    return rs;
}

struct EnvOverride {
    std::string name;
    EnvOverride(std::string n, const std::string& value) : name(std::move(n)) { setenv(name.c_str(), value.c_str(), 1); }
    ~EnvOverride() { unsetenv(name.c_str()); }
};

} // namespace

// Needs python3 with matplotlib (the setup's python3-matplotlib), no GL.
TEST(BenchPlots, MatplotlibDrawsTheTreeErrorsOfResultsCsv) {
    const auto dir = tempDir("mpl");
    const std::vector<Record> rs = plotRecords();
    std::ofstream(dir / "results.csv") << toCsv(rs);
    const auto files = writeBenchPlots(dir / "plots", dir / "results.csv");
    // Per scenario with two or more policies, the overview, time vs trees, flicker.
    std::set<std::string> names;
    for (const auto& f : files) names.insert(f.filename().string());
    for (const char* want : {"time_vs_error.png", "time_vs_error_fly_through_204_trees.png", "time_vs_trees.png",
                             "flicker.png"})
        EXPECT_TRUE(names.count(want)) << want;
    EXPECT_EQ(files.size(), 4u); // no per-scenario plot for a scenario with one policy
    for (const auto& f : files) {
        const image::LinearImage img = image::readImage(f.string());
        EXPECT_GE(img.width, 600) << f;
        EXPECT_GE(img.height, 400) << f;
    }
    // What the overview shows is the CSV's tree error, one marker per policy, and its Pareto
    // front is bench::paretoFront's.
    const nlohmann::json manifest = nlohmann::json::parse(std::ifstream(dir / "plots" / "plots.json"));
    const nlohmann::json* overview = nullptr;
    for (const auto& p : manifest.at("plots"))
        if (p.at("file") == "time_vs_error.png") overview = &p;
    ASSERT_NE(overview, nullptr);
    EXPECT_EQ(overview->at("scenario"), "fly-through 204 trees");
    EXPECT_NE(overview->at("y_label").get<std::string>().find("tree RMSE"), std::string::npos);
    std::vector<CostErrorPoint> points;
    for (std::size_t i = 0; i < 4; ++i) {
        const auto& s = overview->at("series")[i];
        EXPECT_EQ(s.at("name"), rs[i].policy);
        EXPECT_DOUBLE_EQ(s.at("x").get<double>(), rs[i].frameMsMedian);
        EXPECT_DOUBLE_EQ(s.at("tree_rmse").get<double>(), rs[i].treeRmse);
        EXPECT_NEAR(s.at("tree_signal_error_percent").get<double>(), std::abs(100 * rs[i].treeSignalError), 1e-9);
        points.push_back({rs[i].frameMsMedian, rs[i].treeRmse});
    }
    std::vector<std::vector<double>> front;
    for (std::size_t i : paretoFront(points)) front.push_back({points[i].costMs, points[i].error});
    EXPECT_EQ(overview->at("pareto_front").get<std::vector<std::vector<double>>>(), front);
    EXPECT_EQ(front.size(), 3u); // level2 is dominated by auto

    // With model errors the first panel and its front use them (on 4x4 blocks), whatever the
    // 1-spp RMSE says; the reference is named.
    std::vector<Record> withModel = rs;
    const double modelErrors[] = {1e-7, 0.02, 0.01, 0.03}; // level0 is the reference itself
    for (std::size_t i = 0; i < 4; ++i) withModel[i].treeModelRmseBlock = modelErrors[i];
    for (Record& r : withModel) r.referenceSpp = 16;
    withModel.resize(4); // no time-vs-trees lines: one plot fewer to draw
    const auto dir2 = tempDir("mpl_model");
    std::ofstream(dir2 / "results.csv") << toCsv(withModel);
    writeBenchPlots(dir2 / "plots", dir2 / "results.csv");
    const nlohmann::json m2 = nlohmann::json::parse(std::ifstream(dir2 / "plots" / "plots.json"));
    const nlohmann::json* model = nullptr;
    for (const auto& p : m2.at("plots"))
        if (p.at("file") == "time_vs_error.png") model = &p;
    ASSERT_NE(model, nullptr);
    EXPECT_EQ(model->at("error"), "tree_model_rmse_4x4");
    EXPECT_EQ(model->at("reference"), "level 0 at 16 spp");
    EXPECT_NE(model->at("y_label").get<std::string>().find("model RMSE"), std::string::npos);
    std::vector<CostErrorPoint> modelPoints;
    for (std::size_t i = 0; i < 4; ++i) modelPoints.push_back({withModel[i].frameMsMedian, modelErrors[i]});
    std::vector<std::vector<double>> modelFront;
    for (std::size_t i : paretoFront(modelPoints)) modelFront.push_back({modelPoints[i].costMs, modelPoints[i].error});
    EXPECT_EQ(model->at("pareto_front").get<std::vector<std::vector<double>>>(), modelFront);
    EXPECT_EQ(modelFront.size(), 2u); // level3 (30 ms, 0.01) and level0: it dominates auto and level2
}

TEST(BenchPlots, WithoutMatplotlibThePlotStepFailsNamingThePackage) {
    const auto dir = tempDir("nompl");
    std::ofstream(dir / "results.csv") << toCsv(plotRecords());
    // A Python without site packages: no matplotlib.
    const auto wrapper = dir / "python3-bare";
    std::ofstream(wrapper) << "#!/bin/sh\nexec python3 -S -I \"$@\"\n";
    std::filesystem::permissions(wrapper, std::filesystem::perms::owner_all);
    for (const std::string& python : std::vector<std::string>{wrapper.string(), (dir / "no-such-python3").string()}) {
        EnvOverride env("CONIFER_PYTHON", python);
        try {
            writeBenchPlots(dir / "plots", dir / "results.csv");
            FAIL() << python << ": no CheckFailed";
        } catch (const CheckFailed& e) {
            EXPECT_NE(std::string(e.what()).find("python3-matplotlib"), std::string::npos) << e.what();
        }
    }
    // A results.csv without the tree error: the column is named.
    std::ofstream(dir / "bad.csv") << "scenario,group,policy,trees,width,height,frame_ms_median\n\"a\",\"b\",\"c\",1,2,3,4\n";
    try {
        writeBenchPlots(dir / "plots", dir / "bad.csv");
        FAIL() << "no CheckFailed";
    } catch (const CheckFailed& e) {
        EXPECT_NE(std::string(e.what()).find("no column 'tree_rmse'"), std::string::npos) << e.what();
    }
}
