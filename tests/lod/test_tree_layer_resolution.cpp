// Level 4's crowns through a tree layer at a fraction of the frame's resolution
// (lod.crown_resolution, FrameRenderer::setCrownResolution; docs/lod.md "The tree layer at
// reduced resolution"), on both level paths:
//   - at 1 the layer is main's, bit for bit: the same image as a renderer that never drew a
//     reduced layer, and "off" stays "off";
//   - at 1/2 and 1/4 the tree signal (the light the trees take from their background, summed
//     over the frame) is within a stated bound of full resolution;
//   - a near occluder (a mountain's ridge, crowns standing behind it) takes none of the crowns
//     behind it: the pixels nearer than every crown are the full-resolution frame's, exactly.
// The figures are printed ("[crown-resolution] ...") and copied into docs/lod.md.
#include "render/camera.hpp"
#include "render/frame_renderer.hpp"
#include "render/render_target.hpp"
#include "scene/scene.hpp"
#include "terrain/fractal_terrain.hpp"

#include "lod_crown_frames.hpp"
#include "tree_signal.hpp"
#include "support/gl_suite.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

using namespace conifer;
using conifer::lodtest::treeSignal;

namespace {

class TreeLayerResolutionGl : public conifer::testing::GlSuite {};

using Path = render::FrameRenderer::LodPath;

// The frame's depth (reversed Z), rows top to bottom as RenderTarget::read.
std::vector<float> readDepth(const render::RenderTarget& t) {
    std::vector<float> rows(static_cast<std::size_t>(t.width()) * t.height()), out(rows.size());
    glPixelStorei(GL_PACK_ALIGNMENT, 4);
    glGetTextureImage(t.depthTexture(), 0, GL_DEPTH_COMPONENT, GL_FLOAT, static_cast<GLsizei>(rows.size() * sizeof(float)),
                      rows.data());
    for (int y = 0; y < t.height(); ++y)
        std::copy_n(&rows[static_cast<std::size_t>(t.height() - 1 - y) * t.width()], t.width(),
                    &out[static_cast<std::size_t>(y) * t.width()]);
    return out;
}

} // namespace

// At 1 nothing changes: a renderer that drew reduced layers before gives, at 1, the image of
// one that never did ("layer" and "cull", the frame's own depth shared as before), and "off"
// at 1 draws no layer.
TEST_F(TreeLayerResolutionGl, FullResolutionIsMainsLayerBitForBit) {
    const scene::Scene s = scene::loadScene(std::string(CONIFER_TEST_SCENES "/paper_5_2_204_trees.json"));
    render::FrameRenderer fresh(*shaders_, s), used(*shaders_, s);
    for (auto* r : {&fresh, &used}) r->setWaitForLodCounts(true);
    const render::CameraView cam = render::sceneCamera(s);
    render::RenderTarget a(240, 135), b(240, 135);
    for (const Path path : {Path::Cpu, Path::Gpu}) {
        fresh.setLodPath(path);
        used.setLodPath(path);
        for (const std::string mode : {"off", "layer", "cull"}) {
            const std::string what = std::string(path == Path::Cpu ? "CPU " : "GPU ") + mode;
            const image::LinearImage want = renderCrowns(fresh, s, "4", mode, cam, a, 1.0);
            renderCrowns(used, s, "4", mode, cam, b, 0.5);
            renderCrowns(used, s, "4", mode, cam, b, 0.25);
            const image::LinearImage got = renderCrowns(used, s, "4", mode, cam, b, 1.0);
            EXPECT_EQ(used.stats().crownResolution, 1.0) << what;
            EXPECT_EQ(maxAbsDifference(want, got), 0.0) << what;
        }
        // "off" at 1 is the back-to-front draw: the layer would add its composite's draw.
        renderCrowns(fresh, s, "4", "off", cam, a, 1.0);
        const std::size_t drawsOff = fresh.stats().treeDrawCalls;
        renderCrowns(fresh, s, "4", "layer", cam, a, 1.0);
        EXPECT_GT(fresh.stats().treeDrawCalls, drawsOff);
    }
}

// FrameRenderer::setDrawTrees(false), the background the viewer's budget error measures the
// tree pixels against: the image of the same scene without trees, bit for bit, on both paths,
// and the trees back after it.
TEST_F(TreeLayerResolutionGl, WithoutTreesIsTheTreelessScene) {
    const scene::Scene s = scene::loadScene(std::string(CONIFER_TEST_SCENES "/paper_5_2_204_trees.json"));
    const scene::Scene bare = withoutTrees(s);
    render::FrameRenderer r(*shaders_, s), rb(*shaders_, bare);
    r.setWaitForLodCounts(true);
    const render::CameraView cam = render::sceneCamera(s);
    render::RenderTarget target(240, 135);
    const image::LinearImage want = renderCrowns(rb, bare, "auto", "off", cam, target, 1.0);
    for (const Path path : {Path::Cpu, Path::Gpu}) {
        r.setLodPath(path);
        const image::LinearImage with = renderCrowns(r, s, "auto", "off", cam, target, 1.0);
        r.setDrawTrees(false);
        const image::LinearImage without = renderCrowns(r, s, "auto", "off", cam, target, 1.0);
        EXPECT_EQ(r.stats().treesPerLevel[2] + r.stats().treesPerLevel[4], 0u);
        r.setDrawTrees(true);
        EXPECT_EQ(maxAbsDifference(without, want), 0.0);
        EXPECT_GT(maxAbsDifference(with, want), 0.1) << "the trees are seen";
        EXPECT_EQ(maxAbsDifference(renderCrowns(r, s, "auto", "off", cam, target, 1.0), with), 0.0) << "and back";
    }
}

// The tree signal at 1/2 and 1/4 against full resolution: each layer texel is one eye ray
// through the crowns, upsampled bilinearly, so the frame's sum of the layer's coverage is an
// estimate of the full-resolution one from 1/4 (1/16) of its rays. Bound: 2 % at 1/2, 4 % at
// 1/4 (the measured figures are printed). Both paths give the same images.
TEST_F(TreeLayerResolutionGl, TreeSignalAtHalfAndQuarterResolutionIsWithinItsBound) {
    struct Case {
        std::string file, level;
    };
    const std::vector<Case> cases = {{"paper_5_2_204_trees.json", "4"}, {"forest_stand_100.json", "4"}};
    for (const Case& c : cases) {
        const scene::Scene s = scene::loadScene(std::string(CONIFER_TEST_SCENES "/") + c.file);
        const scene::Scene bare = withoutTrees(s);
        render::FrameRenderer r(*shaders_, s), rb(*shaders_, bare);
        r.setWaitForLodCounts(true);
        const render::CameraView cam = render::sceneCamera(s);
        render::RenderTarget target(320, 180);
        const image::LinearImage treeless = renderCrowns(rb, bare, c.level, "off", cam, target, 1.0);
        image::LinearImage gpuImage[2];
        for (const Path path : {Path::Cpu, Path::Gpu}) {
            r.setLodPath(path);
            const image::LinearImage full = renderCrowns(r, s, c.level, "layer", cam, target, 1.0);
            const double signalFull = treeSignal(full, treeless);
            ASSERT_GT(r.stats().treesPerLevel[4], 0u) << c.file;
            ASSERT_LT(signalFull, 0.0) << c.file << ": the crowns darken the frame";
            int k = 0;
            for (const double resolution : {0.5, 0.25}) {
                const image::LinearImage im = renderCrowns(r, s, c.level, "off", cam, target, resolution);
                EXPECT_EQ(r.stats().crownResolution, resolution);
                const double rel = treeSignal(im, treeless) / signalFull - 1.0;
                const double bound = resolution == 0.5 ? 0.02 : 0.04;
                std::printf("[crown-resolution] %s level %s %s: tree signal at %.2f vs 1: %+.2f %% (bound %.0f %%), max "
                            "pixel difference %.3f\n",
                            c.file.c_str(), c.level.c_str(), path == Path::Cpu ? "CPU" : "GPU", resolution, 100.0 * rel,
                            100.0 * bound, maxAbsDifference(im, full));
                EXPECT_LE(std::abs(rel), bound) << c.file << " at " << resolution;
                if (path == Path::Gpu) {
                    EXPECT_LE(maxAbsDifference(im, gpuImage[k]), 1e-5) << c.file << " at " << resolution << ": CPU vs GPU";
                } else {
                    gpuImage[k] = im;
                }
                ++k;
            }
        }
    }
}

// A ridge in front of crowns: a mountain between the eye and a row of pines standing behind
// its summit, some crowns above the ridge line, some behind it. The farthest-depth layer
// texels that straddle the ridge hold the crowns behind it; the upsampling must keep them off
// the ridge's pixels. Every pixel nearer than all the crowns (the ridge, the slope in front)
// is the full-resolution frame's, exactly, at 1/2, 1/3 and 1/4, while crowns are seen within
// a texel of those pixels (so the test sees the edge it is about).
TEST_F(TreeLayerResolutionGl, NoCrownBleedsOverANearRidge) {
    scene::Scene s = scene::loadScene(std::string(CONIFER_TEST_SCENES "/single_simple_pine.json"));
    s.terrain.extentWorld = 400;
    s.terrain.heightWorld = 60;
    s.terrain.subdivisions = 8;
    const terrain::FractalTerrain relief(s.terrain);
    // The summit, on a grid of 4 m.
    glm::vec2 summit{0, 0};
    float top = -1e9f;
    for (float z = -150; z <= 150; z += 4)
        for (float x = -150; x <= 150; x += 4)
            if (relief.height(x, z) > top) top = relief.height(x, z), summit = {x, z};
    // The eye 90 m from the summit (towards the terrain's centre), 2 m over the ground, looking
    // over the summit; the pines 20-80 m beyond it, in a fan, so that some stand behind the ridge.
    const glm::vec2 away = glm::length(summit) > 1 ? -glm::normalize(summit) : glm::vec2(1, 0);
    const glm::vec2 eyeXZ = summit + 90.0f * away;
    const glm::vec2 across(-away.y, away.x);
    s.forest.trees.clear();
    for (int i = 0; i < 24; ++i) {
        const float behind = 20.0f + 60.0f * static_cast<float>(i % 6) / 5.0f;
        const float side = (static_cast<float>(i / 6) - 1.5f) * 9.0f;
        const glm::vec2 p = summit - behind * away + side * across;
        s.forest.trees.push_back({"simple_pine", p, 15.0f * static_cast<float>(i), 1.0f});
    }
    const float eyeY = relief.height(eyeXZ.x, eyeXZ.y) + 2.0f;
    render::CameraView cam = render::sceneCamera(s);
    cam.eye = {eyeXZ.x, eyeY, eyeXZ.y};
    cam.target = {summit.x, top + 4.0f, summit.y};
    const scene::Scene bare = withoutTrees(s);
    render::FrameRenderer r(*shaders_, s), rb(*shaders_, bare);
    r.setWaitForLodCounts(true);
    constexpr int kW = 320, kH = 180;
    render::RenderTarget target(kW, kH);
    const image::LinearImage treeless = renderCrowns(rb, bare, "4", "off", cam, target, 1.0);
    // Nearer than every crown: view depth below 0.8 of the nearest tree's distance less its
    // radius (the crowns' points lie farther along the view axis than that).
    float nearestTree = 1e9f;
    for (const forest::TreeInstance& t : r.world().instances) {
        const forest::TreeModel& m = r.world().prototypes[t.prototype].model;
        const glm::vec3 centre = t.position + glm::vec3(m.sphereCentre) * t.scale;
        nearestTree = std::min(nearestTree, glm::length(centre - cam.eye) - t.scale * static_cast<float>(m.sphereRadiusWorld));
    }
    const render::CameraMatrices m = render::cameraMatrices(cam, kW, kH);
    const glm::vec3 forward = glm::normalize(cam.target - cam.eye);
    const glm::vec4 clip = m.viewProjection * glm::vec4(cam.eye + forward * (0.8f * nearestTree), 1.0f);
    const float nearDepth = clip.z / clip.w; // reversed Z: nearer is larger
    for (const Path path : {Path::Cpu, Path::Gpu}) {
        r.setLodPath(path);
        const image::LinearImage full = renderCrowns(r, s, "4", "off", cam, target, 1.0);
        const std::vector<float> depth = readDepth(target);
        ASSERT_EQ(r.stats().treesPerLevel[4], s.forest.trees.size() - r.stats().treesCulled);
        std::vector<unsigned char> near(depth.size()), tree(depth.size());
        std::size_t nearCount = 0, treeCount = 0;
        for (std::size_t i = 0; i < depth.size(); ++i) {
            near[i] = depth[i] > nearDepth;
            tree[i] = std::abs(lodtest::signalLuma(&full.rgba[4 * i]) - lodtest::signalLuma(&treeless.rgba[4 * i])) > 1e-4;
            nearCount += near[i];
            treeCount += tree[i];
            if (near[i]) {
                ASSERT_FALSE(tree[i]) << "a crown in front of the ridge at pixel " << i;
            }
        }
        ASSERT_GT(nearCount, static_cast<std::size_t>(kW * kH / 10)) << "the ridge fills part of the frame";
        ASSERT_GT(treeCount, 100u) << "crowns are seen over the ridge";
        for (const double resolution : {0.5, 1.0 / 3.0, 0.25}) {
            const int texel = static_cast<int>(std::lround(1.0 / resolution));
            // Ridge pixels within a texel of a crown's pixel: where a layer texel straddles the edge.
            std::size_t edge = 0;
            for (int y = 0; y < kH; ++y)
                for (int x = 0; x < kW; ++x) {
                    if (!near[static_cast<std::size_t>(y) * kW + x]) continue;
                    bool byCrown = false;
                    for (int dy = -texel; dy <= texel && !byCrown; ++dy)
                        for (int dx = -texel; dx <= texel && !byCrown; ++dx) {
                            const int u = std::clamp(x + dx, 0, kW - 1), v = std::clamp(y + dy, 0, kH - 1);
                            byCrown = tree[static_cast<std::size_t>(v) * kW + u];
                        }
                    edge += byCrown;
                }
            const image::LinearImage im = renderCrowns(r, s, "4", "off", cam, target, resolution);
            // CONIFER_CROWN_RESOLUTION_DUMP=DIR: the frames, to look at.
            if (const char* dir = std::getenv("CONIFER_CROWN_RESOLUTION_DUMP"); dir && path == Path::Gpu) {
                image::writeImage(std::string(dir) + "/ridge_" + std::to_string(texel) + ".png", im, {});
                if (texel == 2) image::writeImage(std::string(dir) + "/ridge_1.png", full, {});
            }
            double bleed = 0;
            std::size_t bled = 0;
            for (std::size_t i = 0; i < depth.size(); ++i) {
                if (!near[i]) continue;
                double d = 0;
                for (int ch = 0; ch < 4; ++ch) d = std::max(d, static_cast<double>(std::abs(im.rgba[4 * i + ch] - full.rgba[4 * i + ch])));
                bleed = std::max(bleed, d);
                bled += d > 0;
            }
            std::printf("[crown-resolution] ridge %s at %.2f: %zu ridge pixels (%zu within a texel of a crown), %zu "
                        "crown pixels; ridge pixels changed %zu, max %.3g\n",
                        path == Path::Cpu ? "CPU" : "GPU", resolution, nearCount, edge, treeCount, bled, bleed);
            EXPECT_GT(edge, static_cast<std::size_t>(kW / 4)) << "the ridge line runs under crowns";
            EXPECT_EQ(bled, 0u) << "crowns behind the ridge over it at " << resolution;
        }
    }
}
