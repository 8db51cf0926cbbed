// The runner's level-0 budget (needs a GL context): a scenario whose level-0 work is
// estimated over Suite::maxLevel0Seconds runs without level 0 and without a reference, its
// records null where they would compare with it and carrying the estimate as reason, while a
// scenario under the budget in the same run is measured exactly as when it runs alone. Tiny:
// the one-tree §5.1 scene (2048 needles) at 32x18, one timed frame.
#include "bench/results.hpp"
#include "bench/runner.hpp"
#include "world/level0_budget.hpp"

#include <cmath>
#include <gtest/gtest.h>

using namespace conifer;
using namespace conifer::bench;

namespace {

const std::filesystem::path kScene = std::filesystem::path(CONIFER_TEST_ASSETS) / "scenes" / "paper_5_1_one_16_8_16.json";

Scenario scenario(const std::string& name, int referenceSpp) {
    Scenario s;
    s.name = name;
    s.group = "species";
    s.sceneFile = kScene;
    s.views = {{"scene camera", BenchView::Kind::SceneCamera, {}, {}}};
    s.policies = {"level0", "auto"};
    s.referenceSpp = referenceSpp;
    return s;
}

Suite tinySuite() {
    Suite s;
    s.policies = {{"level0", "0", 0, 0, 0}, {"auto", "auto", 0, 0, 0}};
    s.width = 32;
    s.height = 18;
    s.warmupFrames = 0;
    s.timedFrames = 1;
    // Between the two scenarios' level-0 work: "normal" costs 1 reference sample + 1 timed
    // frame + 1 one-sample image = 3 samples a pixel, "over budget" 64 + 2 = 66.
    const double needles = static_cast<double>(world::buildWorld(scene::loadScene(kScene)).landscapeCounts.needles);
    s.maxLevel0Seconds = needles * 10 / world::kLevel0NeedlesPerSecondReference;
    return s;
}

const Record& find(const BenchResults& res, const std::string& scenario, const std::string& policy) {
    for (const Record& r : res.records)
        if (r.scenario == scenario && r.policy == policy) return r;
    throw std::runtime_error("no record " + scenario + " / " + policy);
}

TEST(BenchLevel0SkipGl, OverBudgetSkipsLevel0WithItsReasonAndLeavesOthersAlone) {
    RunOptions alone;
    alone.suite = tinySuite();
    alone.suite.scenarios = {scenario("normal", 1)};
    EXPECT_EQ(level0SamplesPerPixel(alone.suite, alone.suite.scenarios[0]), 3);
    const BenchResults a = runBench(alone);

    RunOptions both = alone;
    both.suite.scenarios.push_back(scenario("over budget", 64));
    EXPECT_EQ(level0SamplesPerPixel(both.suite, both.suite.scenarios[1]), 66);
    const BenchResults b = runBench(both);
    ASSERT_EQ(b.records.size(), 4u);
    // Only the normal scenario's reference and its tree-less twin were rendered.
    EXPECT_EQ(b.settings.referencesRendered, 2u);

    // The normal scenario: measured, and the same as alone.
    for (const std::string policy : {"level0", "auto"}) {
        const Record& r = find(b, "normal", policy);
        const Record& r0 = find(a, "normal", policy);
        EXPECT_TRUE(r.level0SkipReason.empty()) << policy;
        EXPECT_GT(r.frameMsMedian, 0) << policy;
        EXPECT_TRUE(std::isfinite(r.treeRmse)) << policy;
        EXPECT_GT(r.treeCoverage, 0) << policy;
        EXPECT_EQ(r.treeRmse, r0.treeRmse) << policy;
        EXPECT_EQ(r.imageRmse, r0.imageRmse) << policy;
        EXPECT_EQ(r.referenceSpp, 1);
        EXPECT_LT(r.level0EstimateSeconds, both.suite.maxLevel0Seconds);
    }

    // The scenario over budget: level 0's record kept, null, with the estimate as reason.
    const Record& z = find(b, "over budget", "level0");
    EXPECT_EQ(z.level0SkipReason.rfind("level 0 would take about ", 0), 0u) << z.level0SkipReason;
    EXPECT_NE(z.level0SkipReason.find(" here ("), std::string::npos) << z.level0SkipReason;
    EXPECT_NE(z.level0SkipReason.find("), over the bench's --max-level0-seconds"), std::string::npos)
        << z.level0SkipReason;
    EXPECT_NE(z.level0SkipReason.find("x 66 spp"), std::string::npos) << z.level0SkipReason;
    EXPECT_GT(z.level0EstimateSeconds, both.suite.maxLevel0Seconds);
    EXPECT_TRUE(std::isnan(z.frameMsMedian));
    EXPECT_TRUE(std::isnan(z.treeRmse));
    EXPECT_EQ(z.frames, 0);
    // auto still runs and is timed; its errors have nothing to compare with.
    const Record& au = find(b, "over budget", "auto");
    EXPECT_EQ(au.level0SkipReason, z.level0SkipReason);
    EXPECT_GT(au.frameMsMedian, 0);
    EXPECT_EQ(au.frames, 1);
    EXPECT_GT(au.treeGeometryBytes, 0);
    EXPECT_GT(au.treeInstanceBytes, 0);
    for (double v : {au.treeRmse, au.treePsnrDb, au.treeSsim, au.treeSignalError, au.treeCoverage, au.imageRmse,
                     au.imagePsnrDb, au.imageSsim, au.alphaRmse, au.speedupVsLevel0})
        EXPECT_TRUE(std::isnan(v));

    // The writers: null with the reason in JSON, empty in CSV, n/a and the reason in Markdown.
    const nlohmann::json j = toJson(z);
    EXPECT_TRUE(j.at("frame_ms_median").is_null());
    EXPECT_TRUE(j.at("tree_rmse").is_null());
    EXPECT_EQ(j.at("level0_skip_reason").get<std::string>(), z.level0SkipReason);
    EXPECT_TRUE(toJson(au).at("tree_psnr_db").is_null());
    EXPECT_TRUE(toJson(find(b, "normal", "auto")).at("level0_skip_reason").is_null());
    EXPECT_NE(toCsv(b.records).find(z.level0SkipReason), std::string::npos);
    const std::string md = markdownTable(b.records);
    EXPECT_NE(md.find("over budget: level 0 and the reference n/a: " + z.level0SkipReason), std::string::npos) << md;
    EXPECT_EQ(md.find("normal: level 0 and the reference n/a"), std::string::npos);
}

} // namespace
