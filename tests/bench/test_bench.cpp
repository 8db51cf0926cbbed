// BenchCpu: the bench's GL-free parts. No GL context is needed.
#include "bench/frame_statistics.hpp"
#include "bench/plot.hpp"
#include "bench/reference_cache.hpp"
#include "bench/report_plots.hpp"
#include "bench/results.hpp"
#include "bench/suite.hpp"
#include "core/error.hpp"
#include "core/rng.hpp"
#include "image/image_file.hpp"
#include "scene/scene.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>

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
    // The scene a new user opens first, under every level and auto (issue 17).
    const auto def = std::find_if(f.scenarios.begin(), f.scenarios.end(), [](auto& s) { return s.group == "default"; });
    ASSERT_NE(def, f.scenarios.end());
    EXPECT_EQ(def->sceneFile.filename(), "default.json");
    for (const char* p : {"level0", "level1", "level2", "level3", "auto"})
        EXPECT_NE(std::find(def->policies.begin(), def->policies.end(), p), def->policies.end()) << p;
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
    const auto c = viewCamera({"away", BenchView::Kind::LookAway, {}}, s);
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
    a.fragmentsMedian = 12345;
    a.rmse = 0.05;
    a.psnrDb = 26;
    a.ssim = 0.9;
    a.paperSeconds = 85;
    Record b = a;
    b.policy = "auto";
    b.level = "auto";
    b.frameMsMedian = 50;
    b.lodDrawn = true;
    std::vector<Record> rs = {a, b};
    computeSpeedups(rs);
    EXPECT_DOUBLE_EQ(rs[0].speedupVsLevel0, 1.0);
    EXPECT_DOUBLE_EQ(rs[1].speedupVsLevel0, 4.0);
    const nlohmann::json j = toJson(rs[1]);
    EXPECT_TRUE(j.at("gpu_ms_median").is_null()); // NaN -> null
    EXPECT_DOUBLE_EQ(j.at("speedup_vs_level0").get<double>(), 4.0);
    // Every JSON key is a CSV column and the reverse.
    std::set<std::string> keys, cols(csvColumns().begin(), csvColumns().end());
    for (const auto& item : j.items()) keys.insert(item.key());
    EXPECT_EQ(keys, cols);
    for (const char* k : {"scenario", "policy", "width", "height", "trees", "frame_ms_median", "frame_ms_p95",
                          "gpu_ms_median", "psnr_db", "rmse", "perceptual", "alpha_error", "speedup_vs_level0"})
        EXPECT_TRUE(keys.count(k)) << k;
    const std::string csv = toCsv(rs);
    EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 3);
    EXPECT_NE(csv.find("\"5.2 36 trees\",\"5.2\",\"auto\""), std::string::npos) << csv;
    const auto lines = headlineLines(rs);
    ASSERT_EQ(lines.size(), 1u);
    EXPECT_NE(lines[0].find("= 4.00x"), std::string::npos) << lines[0];
    EXPECT_NE(markdownTable(rs).find("| 85 |"), std::string::npos);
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

TEST(BenchCpu, AxisTicksAndFit) {
    Axis lin{"", 0, 10, false};
    EXPECT_EQ(axisTicks(lin, 5), (std::vector<double>{0, 2, 4, 6, 8, 10}));
    Axis lg{"", 3, 20000, true};
    EXPECT_EQ(axisTicks(lg), (std::vector<double>{10, 100, 1000, 10000}));
    Axis fine{"", 0.9, 60, true};
    EXPECT_EQ(axisTicks(fine), (std::vector<double>{1, 2, 5, 10, 20, 50}));
    Axis narrow{"", 150, 700, true}; // under a decade: linear, step >= 550/5 -> 200
    EXPECT_EQ(axisTicks(narrow, 5), (std::vector<double>{200, 400, 600}));
    const Axis a = fitAxis("x", {1, 100, NAN, -5}, true); // NaN and non-positive ignored on log
    EXPECT_LT(a.min, 1);
    EXPECT_GT(a.min, 0.7);
    EXPECT_GT(a.max, 100);
    EXPECT_LT(a.max, 130);
    EXPECT_EQ(tickLabel(0.5), "0.5");
    EXPECT_EQ(tickLabel(20), "20");
    EXPECT_EQ(tickLabel(1000), "1000");
    EXPECT_EQ(tickLabel(0.025), "0.025");
}

TEST(BenchCpu, PlotPutsAMarkerWhereTheDataIs) {
    PlotSpec p;
    p.x = {"x", 1, 100, true};
    p.y = {"y", 0, 10, false};
    Series s;
    s.color = {0, 0, 1};
    s.lines = false;
    s.x = {10};
    s.y = {5};
    p.series = {s};
    const PlotFrame f = plotFrame(p);
    EXPECT_NEAR(f.toPixelX(10), (f.left + f.right) / 2.0, 1e-9); // log midpoint
    EXPECT_NEAR(f.toPixelY(5), (f.top + f.bottom) / 2.0, 1e-9);
    const image::LinearImage img = drawPlot(p);
    const float* px = img.pixel(static_cast<int>(std::lround(f.toPixelX(10))), static_cast<int>(std::lround(f.toPixelY(5))));
    EXPECT_EQ(px[0], 0.0f);
    EXPECT_EQ(px[2], 1.0f);
    // And nowhere near another data position (a quarter of the way along both axes).
    const float* far = img.pixel(static_cast<int>(f.toPixelX(std::sqrt(10.0))) + 1, static_cast<int>(f.toPixelY(2.5)) + 1);
    EXPECT_FALSE(far[0] == 0.0f && far[2] == 1.0f);
}

TEST(BenchCpu, FontDrawsDistinctGlyphsInsideTheirCells) {
    std::set<std::vector<unsigned char>> shapes;
    const std::string chars = "0123456789ABCDEFGHIJKLMNOPQRSTUVWXYZ.,;-+*/:()%=_<>[]'";
    for (char c : chars) {
        const unsigned char* r = glyphRows(c);
        std::vector<unsigned char> v(r, r + 7);
        for (unsigned char row : v) EXPECT_LT(row, 0x20) << c; // 5 columns
        EXPECT_TRUE(shapes.insert(v).second) << "glyph '" << c << "' duplicates another";
    }
    EXPECT_EQ(glyphRows('a'), glyphRows('A'));
    Canvas canvas(40, 12, {1, 1, 1});
    canvas.text(1, 2, "8", {0, 0, 0}, 1);
    int inked = 0, outside = 0;
    for (int y = 0; y < 12; ++y)
        for (int x = 0; x < 40; ++x) {
            const bool ink = canvas.image().pixel(x, y)[0] == 0.0f;
            const bool inCell = x >= 1 && x < 6 && y >= 2 && y < 9;
            inked += ink && inCell;
            outside += ink && !inCell;
        }
    EXPECT_EQ(inked, 17); // '8': 3 + 2 + 2 + 3 + 2 + 2 + 3 set bits
    EXPECT_EQ(outside, 0);
}

TEST(BenchCpu, PlotsAreWrittenAsPngs) {
    std::vector<Record> rs;
    for (auto [policy, ms, err] : {std::tuple{"level0", 200.0, 0.02}, {"auto", 40.0, 0.03}, {"level3", 30.0, 0.2}}) {
        Record r;
        r.scenario = "5.2 36 trees";
        r.group = "5.2";
        r.policy = policy;
        r.trees = 36;
        r.width = 320;
        r.height = 180;
        r.frameMsMedian = ms;
        r.rmse = err;
        rs.push_back(r);
    }
    const auto dir = tempDir("plots");
    const auto files = writeBenchPlots(dir, rs);
    EXPECT_EQ(files.size(), 3u); // per scenario, the overview, time vs trees
    for (const auto& f : files) {
        const image::LinearImage img = image::readImage(f.string());
        EXPECT_EQ(img.width, 800);
        EXPECT_EQ(img.height, 500);
    }
    const PlotSpec p = timeVsErrorPlot(rs, "5.2 36 trees");
    ASSERT_EQ(p.series.front().name, "pareto front");
    EXPECT_EQ(p.series.front().x, (std::vector<double>{30, 40, 200})); // all three non-dominated
    EXPECT_EQ(fileSlug("5.2 36 trees"), "5_2_36_trees");
}
