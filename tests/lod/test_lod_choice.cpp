// The CPU path's level choice (FrameRenderer, docs/lod.md "Where the frame goes") resolves the
// limits once per prototype a frame: each tree must still get the levels and cross-fade
// weights that its own prototype's limits, scaled by the tree, give at its distance. The scene
// is the §5.2 one with a second prototype whose limits differ (taller, thicker needles: lim1 and
// lim3 move), so a tree given the wrong prototype's limits changes level, which the test checks
// happens for some trees (otherwise it could not tell the prototypes apart).
// And level 4 draws no twig clusters: the CPU path tests none for its trees that cross the
// frustum, with the image that it gives without any cluster culling.
#include "render/camera.hpp"
#include "render/frame_renderer.hpp"
#include "render/lod.hpp"
#include "render/lod_clusters.hpp"
#include "render/offscreen.hpp"
#include "scene/scene.hpp"

#include "support/gl_suite.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <string>
#include <vector>

#include <glm/geometric.hpp>

using namespace conifer;

namespace {
class LodChoiceGl : public conifer::testing::GlSuite {};
} // namespace

TEST_F(LodChoiceGl, CpuPathChoosesEachTreesLevelsFromItsOwnPrototypesLimits) {
    scene::Scene s = scene::loadScene(std::string(CONIFER_TEST_SCENES "/") + "paper_5_2_204_trees.json");
    ASSERT_EQ(s.prototypes.size(), 1u);
    scene::TreePrototype tall = s.prototypes[0];
    tall.name = "pine_tall";
    tall.heightWorld = 24;           // lim3: the tree 48 px across, twice as far
    tall.needleRadiusWorld *= 2;     // lim1: the needle's width, twice as far
    s.prototypes.push_back(tall);
    s.lod.level = "auto";

    render::FrameRenderer r(*shaders_, s);
    r.setLod(s.lod);
    r.setCpuLod(true);
    const render::CameraView cam = render::sceneCamera(s);
    render::RenderTarget target(480, 270);
    r.render(cam, target);
    const float pixelAngle = render::cameraMatrices(cam, target.width(), target.height()).pixelAngle;

    const world::World& w = r.world();
    ASSERT_EQ(w.prototypes.size(), 2u);
    std::map<std::uint32_t, std::vector<render::LodTreeDraw>> byTree;
    for (const render::LodTreeDraw& d : r.cpuLodDraws()) byTree[d.instance].push_back(d);
    ASSERT_FALSE(byTree.empty());

    int seen[2] = {0, 0}, otherPrototypeDiffers = 0;
    for (const auto& [instance, draws] : byTree) {
        const forest::TreeInstance& t = w.instances[instance];
        const forest::TreeModel& model = w.prototypes[t.prototype].model;
        const glm::vec3 centre = render::treePointToWorld(t, glm::vec3(model.sphereCentre));
        const float distance = glm::length(centre - cam.eye);
        // From scratch, per tree, as the path did before the per-prototype limits.
        const render::LodChoice want = render::chooseLevel(
            distance, render::treeLodLimits(render::resolveLodLimits(s.lod, model, pixelAngle), s.lod, t.scale, 1.0),
            s.lod.fadeBand);
        const forest::TreeModel& other = w.prototypes[1 - t.prototype].model;
        const render::LodChoice wrong = render::chooseLevel(
            distance, render::treeLodLimits(render::resolveLodLimits(s.lod, other, pixelAngle), s.lod, t.scale, 1.0),
            s.lod.fadeBand);
        if (wrong.nearLevel != want.nearLevel || wrong.farLevel != want.farLevel ||
            std::abs(wrong.weightFar - want.weightFar) > 1e-6f)
            ++otherPrototypeDiffers;
        ++seen[t.prototype];
        const std::string what = "tree " + std::to_string(instance) + " (prototype " + std::to_string(t.prototype) +
                                 ", " + std::to_string(distance) + " m)";
        if (want.weightFar > 0 && want.farLevel != want.nearLevel) {
            ASSERT_EQ(draws.size(), 2u) << what;
            EXPECT_EQ(draws[0].level, want.farLevel) << what;
            EXPECT_FLOAT_EQ(draws[0].weight, want.weightFar) << what;
            EXPECT_EQ(draws[1].level, want.nearLevel) << what;
            EXPECT_FLOAT_EQ(draws[1].weight, 1.0f - want.weightFar) << what;
        } else {
            ASSERT_EQ(draws.size(), 1u) << what;
            EXPECT_EQ(draws[0].level, want.nearLevel) << what;
            EXPECT_FLOAT_EQ(draws[0].weight, 1.0f) << what;
        }
    }
    std::printf("[lod-choice] trees drawn %zu (prototypes %d / %d), choice differs under the other prototype's "
                "limits for %d\n",
                byTree.size(), seen[0], seen[1], otherPrototypeDiffers);
    EXPECT_GT(seen[0], 0);
    EXPECT_GT(seen[1], 0);
    EXPECT_GT(otherPrototypeDiffers, 0) << "both prototypes' limits choose alike here: the test cannot tell them apart";
}

TEST_F(LodChoiceGl, LevelFourTestsNoClustersAndKeepsTheImage) {
    scene::Scene s = scene::loadScene(std::string(CONIFER_TEST_SCENES "/") + "paper_5_2_204_trees.json");
    render::CameraView cam = render::sceneCamera(s);
    // The scene's view turned so that the image's edges cut through trees (as test_gpu_lod).
    const glm::vec3 d = cam.target - cam.eye;
    cam.target = cam.eye + glm::vec3(d.x * 0.8f + d.z * 0.35f, d.y, d.z * 0.8f - d.x * 0.35f);
    auto frame = [&](const std::string& level, bool culling, render::FrameStats& stats) {
        render::FrameRenderer r(*shaders_, s);
        scene::LodSettings lod = s.lod;
        lod.level = level;
        r.setLod(lod);
        r.setCpuLod(true);
        r.setClusterCulling(culling);
        render::RenderTarget target(320, 180);
        r.render(cam, target);
        stats = r.stats();
        return target.read();
    };
    render::FrameStats on{}, off{}, level2{};
    const image::LinearImage culled = frame("4", true, on);
    const image::LinearImage unculled = frame("4", false, off);
    frame("2", true, level2);
    std::printf("[lod-choice] level 4, view cut by the frame: %zu trees crossing, clusters tested %zu (level 2: %zu)\n",
                on.treesCrossing, on.clustersTested, level2.clustersTested);
    ASSERT_GT(on.treesCrossing, 0u) << "no tree crosses the frustum: the test cannot see the culling";
    EXPECT_GT(level2.clustersTested, 0u) << "the same view at level 2 tests its clusters";
    EXPECT_EQ(on.clustersTested, 0u);
    ASSERT_EQ(culled.width, unculled.width);
    ASSERT_EQ(culled.height, unculled.height);
    ASSERT_EQ(culled.rgba.size(), unculled.rgba.size());
    std::size_t differ = 0;
    for (std::size_t i = 0; i < culled.rgba.size(); ++i)
        if (culled.rgba[i] != unculled.rgba[i]) ++differ;
    EXPECT_EQ(differ, 0u) << "values differing with and without cluster culling";
}
