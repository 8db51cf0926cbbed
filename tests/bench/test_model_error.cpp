// The model error and the cheaper reference (needs a GL context; issues #16, #17). The model
// error renders each policy at the reference's samples per pixel, with the same sub-pixel
// offsets, and compares it with the reference on the tree mask: level 0 rendered so is the
// reference itself (0 but for half-float rounding), while another level keeps its own,
// smaller-than-1-spp error. A scenario whose reference is level 2 (the default forest) measures its other
// policies against it while its level 0 is skipped by the estimate. Tiny: the one-tree §5.1
// scene at 64x36, 4 spp.
#include "bench/pareto_check.hpp"
#include "bench/results.hpp"
#include "bench/runner.hpp"
#include "world/level0_budget.hpp"

#include <cmath>
#include <gtest/gtest.h>

using namespace conifer;
using namespace conifer::bench;

namespace {

const std::filesystem::path kScene = std::filesystem::path(CONIFER_TEST_ASSETS) / "scenes" / "paper_5_1_one_16_8_16.json";

const Record& find(const BenchResults& res, const std::string& scenario, const std::string& policy) {
    for (const Record& r : res.records)
        if (r.scenario == scenario && r.policy == policy) return r;
    throw std::runtime_error("no record " + scenario + " / " + policy);
}

TEST(BenchModelErrorGl, Level0IsItsOwnReferenceAndALevel2ReferenceStandsInForIt) {
    RunOptions o;
    Suite& s = o.suite;
    s.policies = {{"level0", "0", 0, 0, 0}, {"level2", "2", 0, 0, 0}, {"level3", "3", 0, 0, 0}, {"auto", "auto", 0, 0, 0}};
    s.width = 64;
    s.height = 36;
    s.warmupFrames = 0;
    s.timedFrames = 1;
    s.referenceSpp = 4;
    Scenario truth;
    truth.name = "level-0 reference";
    truth.group = "5.1";
    truth.sceneFile = kScene;
    truth.views = {{"scene camera", BenchView::Kind::SceneCamera, {}, {}}};
    Scenario cheap = truth;
    cheap.name = "level-2 reference";
    cheap.referenceLevel = "2";
    s.scenarios = {truth, cheap};
    // Level 0 over budget in the second scenario only. A level-2 reference costs level 0
    // nothing: the second's level-0 work is the level0 policy's frames (1 timed + 1 image per
    // view), the first's that and its 4 reference samples.
    EXPECT_EQ(level0SamplesPerPixel(s, truth), 6);
    EXPECT_EQ(level0SamplesPerPixel(s, cheap), 2);
    for (int i = 0; i < 3; ++i) s.scenarios[1].views.push_back(s.scenarios[1].views[0]);
    EXPECT_EQ(level0SamplesPerPixel(s, s.scenarios[1]), 8);
    const double needles = static_cast<double>(world::buildWorld(scene::loadScene(kScene)).landscapeCounts.needles);
    s.maxLevel0Seconds = needles * 7 / world::kLevel0NeedlesPerSecondReference;
    const BenchResults res = runBench(o);

    // Level 0 rendered like the reference is the reference (to the half-float rounding: the
    // cached reference's values and the model image's may round a few values differently).
    const Record& z = find(res, "level-0 reference", "level0");
    ASSERT_TRUE(std::isfinite(z.treeModelRmse));
    EXPECT_LT(z.treeModelRmse, 1e-4);
    EXPECT_LT(z.treeModelRmseBlock, 1e-4);
    EXPECT_EQ(z.referenceLevel, "0");
    EXPECT_GT(z.treeRmse, 0.0); // its one sample a pixel aliases
    for (const char* p : {"level2", "level3", "auto"}) {
        const Record& r = find(res, "level-0 reference", p);
        EXPECT_GT(r.treeModelRmse, 1e-3) << p;
        EXPECT_GT(r.treeModelRmseBlock, 1e-4) << p;
        EXPECT_TRUE(std::isfinite(r.treeModelPsnrDb)) << p;
        EXPECT_TRUE(std::isfinite(r.treeModelSignalError)) << p;
        // Supersampled like the reference: free of the 1-spp aliasing, so no larger than the
        // 1-spp error but by noise. The levels antialias by construction (strips cover their
        // fraction of a pixel, the wood too since its true coverage), so little aliasing is
        // left to take away: level 2 here 0.0880 supersampled against 0.0876 at 1 spp.
        EXPECT_LT(r.treeModelRmse, 1.05 * r.treeRmse) << p;
    }

    // The level-2 reference: level 0 skipped with a reason naming the reference, the other
    // policies measured against level 2, which is its own reference.
    const Record& z2 = find(res, "level-2 reference", "level0");
    EXPECT_TRUE(std::isnan(z2.frameMsMedian));
    EXPECT_NE(z2.level0SkipReason.find("the reference is level 2 at 4 spp"), std::string::npos) << z2.level0SkipReason;
    const Record& l2 = find(res, "level-2 reference", "level2");
    EXPECT_EQ(l2.referenceLevel, "2");
    EXPECT_LT(l2.treeModelRmse, 1e-4);
    EXPECT_GT(l2.treeCoverage, 0.0);
    const Record& l3 = find(res, "level-2 reference", "level3");
    EXPECT_GT(l3.treeModelRmse, 1e-3);
    EXPECT_TRUE(std::isfinite(find(res, "level-2 reference", "auto").treeRmse));

    // The Pareto check names the reference it used.
    const std::vector<ParetoVerdict> v = paretoVerdicts(res.records);
    ASSERT_EQ(v.size(), 2u);
    EXPECT_EQ(v[0].metric, "tree_model_rmse_4x4");
    EXPECT_EQ(v[0].reference, "level 0 at 4 spp");
    EXPECT_EQ(v[1].reference, "level 2 at 4 spp");
    EXPECT_EQ(v[1].fixedLevels.size(), 2u); // level 2 and 3; level 0 was not run
}

} // namespace
