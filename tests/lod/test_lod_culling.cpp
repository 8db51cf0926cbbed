// Twig-cluster culling (render/lod_clusters.hpp): on the CPU, every item lies inside its
// cluster's sphere and a culled cluster has nothing inside the frustum; through a headless GL
// context, a tree crossing the frustum edge renders pixel for pixel as without culling, at
// every level, with the culled proxies not drawn. The figures are printed ("[cull] ...") and
// copied into docs/lod.md.
#include "render/frame_renderer.hpp"
#include "render/lod_clusters.hpp"
#include "render/lod_pass.hpp"
#include "render/offscreen.hpp"
#include "render/tree_pass.hpp"
#include "scene/scene.hpp"
#include "world/world.hpp"

#include "lod_test_scene.hpp"
#include "support/gl_suite.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <glm/geometric.hpp>
#include <glm/trigonometric.hpp>
#include <vector>

using namespace conifer;

namespace {

constexpr float kTreeHeight = 12.0f;

scene::Scene pineScene(const std::string& trees = R"({ "prototype": "simple_pine", "position": [0, 0], "rotation": 20 })") {
    return scene::parseScene(lodPineScene(trees), "lod_cull.json", CONIFER_TEST_SCENES "/../grammars");
}

const forest::TreeModel& pineModel() {
    static const world::World w = world::buildWorld(pineScene());
    return w.prototypes.at(0).model;
}

bool insideSphere(const render::ClusterSphere& s, glm::vec3 p, float r) {
    return glm::length(p - s.centreTree) + r <= s.radiusTree * (1 + 1e-5f) + 1e-6f;
}

// Camera beside the tree, so that the tree crosses the left edge of the image.
render::CameraView edgeView() {
    // Eye 9 m from the trunk, looking 25 degrees right of it (fov 40): the tree fills the
    // image's left part and reaches past its left edge.
    const glm::vec3 eye(0, 0.45f * kTreeHeight, 9);
    const glm::vec3 target = eye + glm::vec3(std::sin(glm::radians(25.0f)), 0.05f, -std::cos(glm::radians(25.0f)));
    return {eye, target, 40, 0.05f, 5000};
}

} // namespace

// Every item of every kind belongs to one cluster, and lies inside that cluster's sphere
// (needle ends grown by the needle radius, cone sprite spheres, twig cylinder ends grown by
// R, wood ends grown by their radii).
TEST(LodCullCpu, EveryItemLiesInItsClusterSphere) {
    const forest::TreeModel& m = pineModel();
    const render::TreeClusters c = render::treeClusters(m);
    const std::vector<render::NeedleGpu> needles = render::explicitNeedles(m);
    const std::vector<render::SegmentGpu> wood = render::branchSegments(m);
    const std::vector<render::ConeGpu> cones = render::needleCones(m);
    const std::vector<render::TwigGpu> twigs = render::twigCylinders(m);
    ASSERT_EQ(c.needleCluster.size(), needles.size());
    ASSERT_EQ(c.woodCluster.size(), wood.size());
    ASSERT_EQ(c.coneCluster.size(), cones.size());
    ASSERT_EQ(c.twigCluster.size(), twigs.size());
    EXPECT_EQ(c.count(), m.twigs.size() + (wood.size() + render::kWoodSegmentsPerCluster - 1) / render::kWoodSegmentsPerCluster);
    for (std::size_t i = 0; i < needles.size(); ++i) {
        const render::ClusterSphere& s = c.spheres.at(c.needleCluster[i]);
        const glm::vec3 b(needles[i].baseLength), d(needles[i].directionRadius);
        const float r = needles[i].directionRadius.w;
        ASSERT_TRUE(insideSphere(s, b, r) && insideSphere(s, b + d * needles[i].baseLength.w, r)) << "needle " << i;
    }
    for (std::size_t i = 0; i < wood.size(); ++i) {
        const render::ClusterSphere& s = c.spheres.at(c.woodCluster[i]);
        const glm::vec3 b(wood[i].baseLength), a(wood[i].axisRadiusBase);
        ASSERT_TRUE(insideSphere(s, b, wood[i].axisRadiusBase.w) &&
                    insideSphere(s, b + a * wood[i].baseLength.w, wood[i].radiusTop.x))
            << "segment " << i;
    }
    const double l = m.cone.params.needleLengthWorld, phi = m.cone.params.needleAngleRad;
    const float reach = static_cast<float>(0.5 * l * std::cos(phi));
    const float sprite = static_cast<float>(std::hypot(0.5 * l * std::cos(phi), l * std::sin(phi)));
    for (std::size_t i = 0; i < cones.size(); ++i) {
        const glm::vec3 centre = glm::vec3(cones[i].apex) + glm::vec3(cones[i].axis) * reach;
        ASSERT_TRUE(insideSphere(c.spheres.at(c.coneCluster[i]), centre, sprite * (1 - 1e-5f))) << "cone " << i;
    }
    const float R = static_cast<float>(m.cone.rimRadiusWorld);
    for (std::size_t i = 0; i < twigs.size(); ++i) {
        const render::ClusterSphere& s = c.spheres.at(c.twigCluster[i]);
        const glm::vec3 b(twigs[i].baseLength), a(twigs[i].axisSpacing);
        ASSERT_TRUE(insideSphere(s, b, R) && insideSphere(s, b + a * twigs[i].baseLength.w, R)) << "twig " << i;
    }
}

// A culled cluster has every needle end outside one frustum plane by more than the padding;
// a frustum holding the whole tree culls nothing; one beside it culls everything.
TEST(LodCullCpu, CulledClustersLieOutsideTheFrustum) {
    const forest::TreeModel& m = pineModel();
    const render::TreeClusters c = render::treeClusters(m);
    const std::vector<render::NeedleGpu> needles = render::explicitNeedles(m);
    const forest::TreeInstance tree{glm::vec3(3, 0, -2), 0.7f, 1.1f, 0, glm::vec3(1)};
    const render::CameraView cam = edgeView();
    const float pixelAngle = render::cameraMatrices(cam, 640, 360).pixelAngle;
    for (const render::CameraView& v : {cam, render::CameraView{{0, 6, 60}, {0, 6, 0}, 30, 0.1f, 1000},
                                        render::CameraView{{0, 6, 60}, {0, 6, 120}, 30, 0.1f, 1000}}) {
        const render::CameraMatrices mats = render::cameraMatrices(v, 640, 360, {0, 0});
        const render::Frustum f = render::frustumOf(mats.viewProjection);
        std::vector<std::uint32_t> mask;
        const std::uint32_t culled = render::clusterVisibility(c, tree, f, v.eye, pixelAngle, mask);
        ASSERT_EQ(mask.size(), c.maskWords());
        std::uint32_t bitsClear = 0;
        for (std::uint32_t i = 0; i < c.count(); ++i) bitsClear += (mask[i / 32] >> (i % 32) & 1u) ? 0 : 1;
        EXPECT_EQ(bitsClear, culled);
        for (std::size_t i = 0; i < needles.size(); ++i) {
            const std::uint32_t k = c.needleCluster[i];
            if (mask[k / 32] >> (k % 32) & 1u) continue;
            // Some one plane has both ends of this needle outside it.
            const glm::vec3 a = render::treePointToWorld(tree, glm::vec3(needles[i].baseLength));
            const glm::vec3 b = render::treePointToWorld(
                tree, glm::vec3(needles[i].baseLength) + glm::vec3(needles[i].directionRadius) * needles[i].baseLength.w);
            bool outside = false;
            for (const glm::vec4& p : f.planes)
                outside = outside || (glm::dot(glm::vec3(p), a) + p.w < 0 && glm::dot(glm::vec3(p), b) + p.w < 0);
            ASSERT_TRUE(outside) << "needle " << i << " of culled cluster " << k;
        }
        std::printf("[cull] view eye (%.0f, %.0f, %.0f): %u of %u clusters culled\n", v.eye.x, v.eye.y, v.eye.z, culled,
                    c.count());
    }
    // Seen whole from 60 m: nothing culled. Looking away: everything.
    std::vector<std::uint32_t> mask;
    const auto frustumOf = [](const render::CameraView& v) {
        return render::frustumOf(render::cameraMatrices(v, 640, 360, {0, 0}).viewProjection);
    };
    const render::CameraView whole{{0, 6, 60}, {0, 6, 0}, 30, 0.1f, 1000}, away{{0, 6, 60}, {0, 6, 120}, 30, 0.1f, 1000};
    EXPECT_EQ(render::clusterVisibility(c, tree, frustumOf(whole), whole.eye, pixelAngle, mask), 0u);
    mask.clear();
    EXPECT_EQ(render::clusterVisibility(c, tree, frustumOf(away), away.eye, pixelAngle, mask), c.count());
}

class LodCullGl : public conifer::testing::GlSuite {};

// A tree crossing the image's left edge, at each level: the frame with cluster culling is
// the frame without it, pixel for pixel; clusters and their proxies are culled, and the
// proxies drawn drop by exactly the proxies culled.
TEST_F(LodCullGl, CrossingTreeRendersAsWithoutCulling) {
    const scene::Scene s = pineScene();
    const render::CameraView cam = edgeView();
    for (const char* level : {"1", "2", "3"}) {
        render::FrameRenderer r(*shaders_, s);
        scene::LodSettings lod = s.lod;
        lod.level = level;
        r.setLod(lod);
        r.setCpuLod(true); // the CPU path's masks and their counts (the GPU path: test_gpu_lod)
        render::RenderTarget target(320, 180);
        r.setClusterCulling(false);
        r.render(cam, target);
        const image::LinearImage all = target.read();
        const render::FrameStats without = r.stats();
        r.setClusterCulling(true);
        r.render(cam, target);
        const image::LinearImage culled = target.read();
        const render::FrameStats with = r.stats();
        EXPECT_EQ(with.treesCrossing, 1u) << "level " << level;
        EXPECT_GT(with.clustersCulled, 0u) << "level " << level;
        EXPECT_LT(with.clustersCulled, with.clustersTested) << "level " << level;
        EXPECT_GT(with.proxiesCulled, 0u) << "level " << level;
        EXPECT_EQ(without.clustersCulled, 0u);
        EXPECT_EQ(with.proxiesDrawn + with.proxiesCulled, without.proxiesDrawn) << "level " << level;
        ASSERT_EQ(all.rgba.size(), culled.rgba.size());
        std::size_t differ = 0;
        for (std::size_t i = 0; i < all.rgba.size(); ++i) differ += all.rgba[i] != culled.rgba[i] ? 1 : 0;
        EXPECT_EQ(differ, 0u) << "level " << level << ": culling changed the image";
        std::printf("[cull] level %s, tree crossing the left edge: %zu of %zu clusters culled, %zu of %zu proxies; "
                    "fragments %lld vs %lld; image identical: %s\n",
                    level, with.clustersCulled, with.clustersTested, with.proxiesCulled, without.proxiesDrawn,
                    with.fragmentsShaded, without.fragmentsShaded, differ == 0 ? "yes" : "no");
    }
}

// The cost it saves: the median CPU frame time (glFinish inside render) with and without
// culling, side by side, for a camera standing among trees at level 1. Printed, not
// asserted (these machines are noisy; tests assert correctness only).
TEST_F(LodCullGl, FrameTimeWithAndWithoutCulling) {
    const scene::Scene s = pineScene(R"({ "prototype": "simple_pine", "position": [0, 0], "rotation": 20 },
        { "prototype": "simple_pine", "position": [-7, -6], "rotation": 80 },
        { "prototype": "simple_pine", "position": [8, -9], "rotation": 140 },
        { "prototype": "simple_pine", "position": [2, -16], "rotation": 200 })");
    render::FrameRenderer r(*shaders_, s);
    scene::LodSettings lod = s.lod;
    lod.level = "1";
    r.setLod(lod);
    r.setCpuLod(true); // the CPU path counts the culled clusters
    render::RenderTarget target(320, 180);
    const render::CameraView cam = edgeView();
    auto median = [&](bool on) {
        r.setClusterCulling(on);
        std::vector<double> ms;
        for (int i = 0; i < 5; ++i) {
            r.render(cam, target);
            ms.push_back(r.stats().cpuMs);
        }
        std::sort(ms.begin(), ms.end());
        return ms[ms.size() / 2];
    };
    median(true); // warm up (shader variants, caches)
    const double off = median(false), on = median(true), off2 = median(false);
    const render::FrameStats st = r.stats();
    r.setClusterCulling(true);
    r.render(cam, target);
    std::printf("[cull] 4 trees at level 1, camera among them: %zu of %zu trees cross the frustum, %zu of %zu clusters "
                "culled (%zu proxies); frame %.1f ms with culling vs %.1f / %.1f ms without (medians of 5)\n",
                r.stats().treesCrossing, r.stats().trees, r.stats().clustersCulled, r.stats().clustersTested,
                r.stats().proxiesCulled, on, off, off2);
    EXPECT_GT(r.stats().clustersCulled, 0u);
    (void)st;
}
