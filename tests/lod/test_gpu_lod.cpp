// The GPU-driven level frames (render/gpu_lod.hpp) against the CPU path they replace
// (FrameRenderer::setCpuLod): on the seed's scenes, at the scene's camera, inside the forest
// and where the frustum cuts trees, at auto and forced levels, the GPU path draws the same
// trees at the same levels with the same weights, in the CPU path's back-to-front order
// within each level across prototypes (level 4 too: one stream of volumes), counts the same per
// level, and gives the same image but for the pixels where the GPU path's per-program order
// (a level's thin wood before its foliage, docs/lod.md "GPU-driven frames") blends
// overlapping trees in another order.
// The differences are printed ("[gpu-lod] ...") and copied into docs/lod.md.
#include "render/frame_renderer.hpp"
#include "render/gpu_lod.hpp"
#include "render/lod_pass.hpp"
#include "render/offscreen.hpp"
#include "scene/scene.hpp"

#include "lod_crown_frames.hpp"
#include "support/gl_suite.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <tuple>
#include <vector>

using namespace conifer;

namespace {

class LodGpuGl : public conifer::testing::GlSuite {};

int levelOf(render::LodProgramKind k) {
    switch (k) {
    case render::LodProgramKind::Volume: return 4;
    case render::LodProgramKind::Twigs: return 3;
    case render::LodProgramKind::Sprites:
    case render::LodProgramKind::Resolved: return 2;
    default: return 1;
    }
}

// One draw as both paths describe it: instance, weight, thin wood and its weight.
using DrawKey = std::tuple<std::uint32_t, float, bool, float>;
// (level, group) -> its draws in drawing order; a group is one multi-draw of the GPU path:
// every prototype's trees at that level (level 4 too: render::TreeVolumePass's atlases).
using Groups = std::map<std::pair<int, std::uint32_t>, std::vector<DrawKey>>;
std::uint32_t groupOf(int /*level*/, std::uint32_t /*prototype*/) { return 0u; }

Groups cpuGroups(const render::FrameRenderer& r) {
    Groups g;
    for (const render::LodTreeDraw& d : r.cpuLodDraws()) {
        const std::uint32_t proto = static_cast<std::uint32_t>(r.world().instances[d.instance].prototype);
        // The wood of a level-4 draw is in its volume: neither path draws it as strips.
        const bool wood = d.drawWood && d.level != 4;
        g[{d.level, groupOf(d.level, proto)}].emplace_back(d.instance, d.weight, wood, wood ? d.woodWeight : 1.0f);
    }
    return g;
}

Groups gpuGroups(const render::FrameRenderer& r) {
    Groups g;
    for (const render::GpuLod::Draw& d : r.lodPass()->gpuLod().readDraws()) {
        const int level = levelOf(d.program);
        const bool wood = d.wood && level != 4;
        EXPECT_EQ(d.prototype, r.world().instances.at(d.instance).prototype);
        g[{level, groupOf(level, d.prototype)}].emplace_back(d.instance, d.fade, wood, wood ? d.woodFade : 1.0f);
    }
    return g;
}

struct Case {
    std::string sceneFile;
    std::string level;
    std::string view; // "scene", "inside", "cut"
};

render::CameraView viewOf(const scene::Scene& s, const render::FrameRenderer& r, const std::string& view) {
    render::CameraView cam = render::sceneCamera(s);
    if (view == "inside") {
        // Among the trees, 2 m above the ground, looking across the stand.
        const float y = r.terrain().height(5, 20) + 2.0f;
        cam.eye = {5, y, 20};
        cam.target = {-40, y + 4, -30};
    } else if (view == "cut") {
        // The scene's view turned so that the image's edges cut through trees.
        const glm::vec3 d = cam.target - cam.eye;
        cam.target = cam.eye + glm::vec3(d.x * 0.8f + d.z * 0.35f, d.y, d.z * 0.8f - d.x * 0.35f);
    }
    return cam;
}

} // namespace

TEST_F(LodGpuGl, SameTreesPerLevelAndSameImageAsTheCpuPath) {
    const std::vector<Case> cases = {
        {"single_simple_pine.json", "auto", "scene"}, {"single_simple_pine.json", "1", "scene"},
        {"single_simple_pine.json", "2", "cut"},      {"single_simple_pine.json", "3", "scene"},
        {"single_simple_pine.json", "4", "scene"},    {"paper_5_2_204_trees.json", "auto", "scene"},
        {"paper_5_2_204_trees.json", "auto", "inside"}, {"paper_5_2_204_trees.json", "auto", "cut"},
        {"paper_5_2_204_trees.json", "3", "cut"},    {"small_forest.json", "auto", "scene"},
        {"small_forest.json", "3", "scene"},         {"small_forest.json", "2", "cut"},
        {"small_forest.json", "1", "scene"},         {"small_forest.json", "2", "scene"},
        {"small_forest.json", "4", "scene"},         {"small_forest.json", "4", "cut"},
        {"forest_stand_100.json", "auto", "scene"},  {"forest_stand_100.json", "4", "scene"},
    };
    std::map<std::string, scene::Scene> scenes;
    for (const Case& c : cases) {
        if (!scenes.count(c.sceneFile)) scenes.emplace(c.sceneFile, scene::loadScene(std::string(CONIFER_TEST_SCENES "/") + c.sceneFile));
        const scene::Scene& s = scenes.at(c.sceneFile);
        render::FrameRenderer r(*shaders_, s);
        scene::LodSettings lod = s.lod;
        lod.level = c.level;
        r.setLod(lod);
        ASSERT_TRUE(r.lodPass() && r.lodPass()->hasGpuLod()) << "the driver lacks what the GPU path needs";
        r.setWaitForLodCounts(true);
        const render::CameraView cam = viewOf(s, r, c.view);
        // The dense stand (6 species prototypes, ~10^8 fragments at 320x180) smaller.
        const bool stand = c.sceneFile == "forest_stand_100.json";
        render::RenderTarget target(stand ? 160 : 240, stand ? 90 : 135);
        const std::string what = c.sceneFile + " level " + c.level + " view " + c.view;

        r.setCpuLod(true);
        r.render(cam, target);
        const image::LinearImage cpu = target.read();
        const render::FrameStats cs = r.stats();
        const Groups cg = cpuGroups(r);
        // The GPU path, as Auto chooses it on every scene, several prototypes too.
        r.setLodPath(render::FrameRenderer::LodPath::Auto);
        r.render(cam, target);
        const image::LinearImage gpu = target.read();
        const render::FrameStats gs = r.stats();
        const Groups gg = gpuGroups(r);

        ASSERT_FALSE(cs.gpuLod) << what;
        ASSERT_TRUE(gs.gpuLod) << what;
        EXPECT_EQ(gs.lodCountsLag, 0) << what;
        for (int l = 0; l < 5; ++l) EXPECT_EQ(gs.treesPerLevel[l], cs.treesPerLevel[l]) << what << " level " << l;
        EXPECT_EQ(gs.treesFading, cs.treesFading) << what;
        EXPECT_EQ(gs.treesCulled, cs.treesCulled) << what;
        EXPECT_EQ(gs.treesCrossing, cs.treesCrossing) << what;
        EXPECT_EQ(gs.trees, cs.trees) << what;
        // The GPU path culls clusters in the vertex stage: it counts every item of the trees
        // drawn, the CPU path those its masks keep plus those they cull.
        EXPECT_EQ(gs.proxiesDrawn, cs.proxiesDrawn + cs.proxiesCulled) << what;
        EXPECT_EQ(gs.conesResolved, cs.conesResolved) << what;
        // Same draws, same weights, same order within each level across prototypes.
        EXPECT_EQ(gg.size(), cg.size()) << what;
        // The fade weights within 1e-6: the GPU's double division (the fade band's weight)
        // need not round as the CPU's does (llvmpipe: 1 float ulp on the stand's fading trees).
        for (const auto& [key, draws] : cg) {
            ASSERT_TRUE(gg.count(key)) << what << ": no GPU draws at level " << key.first;
            const std::vector<DrawKey>& g = gg.at(key);
            ASSERT_EQ(g.size(), draws.size()) << what << ": level " << key.first << " group " << key.second;
            for (std::size_t i = 0; i < draws.size(); ++i) {
                const auto& [ci, cw, cwood, cww] = draws[i];
                const auto& [gi, gw, gwood, gww] = g[i];
                EXPECT_EQ(gi, ci) << what << ": level " << key.first << " group " << key.second << " draw " << i;
                EXPECT_EQ(gwood, cwood) << what << ": level " << key.first << " draw " << i;
                EXPECT_NEAR(gw, cw, 1e-6) << what << ": level " << key.first << " draw " << i;
                EXPECT_NEAR(gww, cww, 1e-6) << what << ": level " << key.first << " draw " << i;
            }
        }
        // The image.
        ASSERT_EQ(cpu.rgba.size(), gpu.rgba.size());
        double maxAbs = 0;
        std::size_t differ = 0, over = 0;
        for (std::size_t i = 0; i < cpu.rgba.size(); i += 4) {
            double m = 0;
            for (std::size_t k = 0; k < 4; ++k) m = std::max(m, static_cast<double>(std::abs(cpu.rgba[i + k] - gpu.rgba[i + k])));
            maxAbs = std::max(maxAbs, m);
            differ += m > 0 ? 1 : 0;
            over += m > 2.0 / 255 ? 1 : 0;
        }
        const std::size_t pixels = cpu.rgba.size() / 4;
        std::printf("[gpu-lod] %s: %zu trees drawn (%zu fading, %zu crossing), levels 1-4 %zu/%zu/%zu/%zu; image: %zu of "
                    "%zu pixels differ (%.3f %%), %zu over 2/255, max %.4f; draw calls %zu (CPU path %zu)\n",
                    what.c_str(), gs.trees, gs.treesFading, gs.treesCrossing, gs.treesPerLevel[1], gs.treesPerLevel[2],
                    gs.treesPerLevel[3], gs.treesPerLevel[4], differ, pixels, 100.0 * differ / pixels, over, maxAbs,
                    gs.treeDrawCalls, cs.treeDrawCalls);
        // One tree, or one level per tree in a view without overlap: exact. Otherwise the
        // golden tests' tolerance (2/255 on at most 0.1 % of pixels, none over 0.25): the
        // group order only permutes the blending of overlapping layers.
        if (c.sceneFile == "single_simple_pine.json") {
            EXPECT_EQ(differ, 0u) << what;
        } else if (stand) {
            // 100 interleaved crowns of 6 prototypes: each level's thin wood is drawn before its
            // foliage (not tree by tree), which in a stand this dense shows wherever a near
            // tree's thin branches lie over a farther crown; the same stand of one prototype
            // measures 8.9 % of pixels over 2/255 at 320x180 (docs/lod.md "GPU-driven frames").
            EXPECT_LE(static_cast<double>(over), 0.15 * pixels) << what;
            EXPECT_LE(maxAbs, 0.25) << what;
        } else {
            // Forced levels 1 and 3 on the two-prototype forest: its near trees' thin wood
            // (drawn at its true coverage since the wood change) lies over farther crowns,
            // which the GPU path draws after every thin branch of the level (above): 33-34
            // of 32 400 pixels over 2/255 (0.10 %), not a misordered prototype (level 4 and
            // auto are bit for bit the CPU path's there).
            const bool thinWoodOverCrowns = c.sceneFile == "small_forest.json" && (c.level == "1" || c.level == "3");
            EXPECT_LE(static_cast<double>(over), (thinWoodOverCrowns ? 0.0015 : 0.001) * pixels) << what;
            EXPECT_LE(maxAbs, 0.25) << what;
        }
    }
}

// The GPU path's cluster culling (each item's cluster sphere tested in the vertex stage)
// never changes the image: a tree crossing the frustum renders alike with and without it.
TEST_F(LodGpuGl, ClusterCullingInTheVertexStageKeepsTheImage) {
    const scene::Scene s = scene::loadScene(CONIFER_TEST_SCENES "/single_simple_pine.json");
    for (const char* level : {"1", "2", "3"}) {
        render::FrameRenderer r(*shaders_, s);
        scene::LodSettings lod = s.lod;
        lod.level = level;
        r.setLod(lod);
        r.setWaitForLodCounts(true);
        render::CameraView cam = render::sceneCamera(s);
        cam.eye = {1.5f, 6.0f, 4.0f}; // close, the tree across the image's left edge
        cam.target = {4.0f, 6.5f, -2.0f};
        render::RenderTarget target(160, 90);
        r.setClusterCulling(false);
        r.render(cam, target);
        const image::LinearImage all = target.read();
        r.setClusterCulling(true);
        r.render(cam, target);
        const image::LinearImage culled = target.read();
        EXPECT_TRUE(r.stats().gpuLod);
        EXPECT_EQ(r.stats().treesCrossing, 1u) << "level " << level;
        std::size_t differ = 0;
        for (std::size_t i = 0; i < all.rgba.size(); ++i) differ += all.rgba[i] != culled.rgba[i] ? 1 : 0;
        EXPECT_EQ(differ, 0u) << "level " << level;
    }
}

// Steady frames: the counters come back kCounterFrames - 1 frames late without waiting, and
// then are those of the frame they belong to (the same view: the same counts).
TEST_F(LodGpuGl, CountsComeBackTwoFramesLate) {
    const scene::Scene s = scene::loadScene(CONIFER_TEST_SCENES "/paper_5_2_204_trees.json");
    render::FrameRenderer r(*shaders_, s);
    r.setLod(s.lod);
    r.setWaitForLodCounts(false); // the viewer's way
    render::RenderTarget target(96, 54);
    const render::CameraView cam = render::sceneCamera(s);
    for (int frame = 1; frame <= 4; ++frame) {
        r.render(cam, target);
        if (frame < render::GpuLod::kCounterFrames) {
            EXPECT_FALSE(r.lodPass()->gpuLod().counts().valid) << "frame " << frame;
        } else {
            EXPECT_TRUE(r.lodPass()->gpuLod().counts().valid);
            EXPECT_EQ(r.lodPass()->gpuLod().counts().frame, static_cast<std::uint64_t>(frame - 2));
            EXPECT_EQ(r.stats().lodCountsLag, 2);
        }
    }
    const render::FrameStats late = r.stats();
    r.setWaitForLodCounts(true);
    r.render(cam, target);
    for (int l = 0; l < 5; ++l) EXPECT_EQ(late.treesPerLevel[l], r.stats().treesPerLevel[l]);
    EXPECT_EQ(late.treesCulled, r.stats().treesCulled);
    EXPECT_GT(late.trees, 0u);
}

// The GPU path's CPU work does not grow with the tree count: on the scale scenes of 10^3 and
// 10^4 trees (one prototype), a frame issues the same draw calls and a bounded number of compute
// dispatches (the CPU path batches level-4 runs of one prototype, so its draws say little
// here; its per-tree loop is what the GPU path removes); both draw the same trees per level. Also printed ("[gpu-lod-scale] ..."): the CPU submission time (render() until its
// last draw call, no glFinish) of both paths side by side, frames interleaved, medians, and the
// GPU memory, as copied into README.md (CONIFER_SCALE_SIZE=WxH, CONIFER_SCALE_TREES=100000 adds
// the 10^5 scene for the README's row).
TEST_F(LodGpuGl, SubmissionWorkIsFlatInTheTreeCount) {
    constexpr int kFrames = 5; // the README's medians
    const char* size = std::getenv("CONIFER_SCALE_SIZE"); // WxH, default 160x90
    int w = 160, h = 90;
    if (size) std::sscanf(size, "%dx%d", &w, &h);
    std::vector<std::string> files = {"bench_scale_1000_trees.json", "bench_scale_10000_trees.json"};
    if (const char* more = std::getenv("CONIFER_SCALE_TREES"); more && std::string(more) == "100000")
        files.push_back("bench_scale_100000_trees.json");
    // CONIFER_SCALE_SCENES=a.json,b.json: the same side-by-side figures on other scenes (the
    // README's default forest and bench_10000_trees rows); the tree-count asserts then skipped.
    const char* scenes = std::getenv("CONIFER_SCALE_SCENES");
    if (scenes) {
        files.clear();
        std::string list = scenes;
        for (std::size_t at = 0; at <= list.size();) {
            const std::size_t comma = std::min(list.find(',', at), list.size());
            if (comma > at) files.push_back(list.substr(at, comma - at));
            at = comma + 1;
        }
    }
    struct Work { std::size_t gpuDraws = 0, cpuDraws = 0, drawn = 0; int sortPasses = 0; };
    std::vector<Work> work;
    for (const std::string& file : files) {
        const scene::Scene s = scene::loadScene(std::string(CONIFER_TEST_SCENES "/") + file);
        render::FrameRenderer r(*shaders_, s);
        r.setLod(s.lod);
        render::RenderTarget target(w, h);
        const render::CameraView cam = render::sceneCamera(s);
        struct Series { std::vector<double> submit, cpu; long long fragments = -1; std::size_t draws = 0; } series[2];
        Work wk;
        std::array<std::size_t, 5> levels[2]{};
        for (int frame = 0; frame < 1 + kFrames; ++frame)
            for (int path = 0; path < 2; ++path) {
                r.setCpuLod(path == 1);
                r.setWaitForLodCounts(true);
                r.render(cam, target);
                const render::FrameStats& st = r.stats();
                ASSERT_EQ(st.gpuLod, path == 0) << file;
                (path == 0 ? wk.gpuDraws : wk.cpuDraws) = st.treeDrawCalls;
                for (int l = 0; l < 5; ++l) levels[path][static_cast<std::size_t>(l)] = st.treesPerLevel[static_cast<std::size_t>(l)];
                if (path == 0) wk.drawn = st.trees;
                series[path].fragments = st.fragmentsShaded;
                series[path].draws = st.drawCalls;
                if (frame < 1) continue;
                series[path].submit.push_back(st.submitMs);
                series[path].cpu.push_back(st.cpuMs);
            }
        EXPECT_EQ(levels[0], levels[1]) << file << ": the two paths choose the same trees per level";
        wk.sortPasses = r.lodPass()->gpuLod().sortPasses();
        auto median = [](std::vector<double> v) {
            std::sort(v.begin(), v.end());
            return v[v.size() / 2];
        };
        const render::FrameStats& st = r.stats();
        std::printf("[gpu-lod-scale] %s (%zu trees, %dx%d): submit GPU path %.2f ms, CPU path %.2f ms; frame (CPU "
                    "clock) %.1f vs %.1f ms; %zu trees drawn, draw calls GPU path %zu, CPU path %zu; sort "
                    "dispatches %d; GPU memory: %zu bytes per instance resident, %zu bytes per-frame buffers, "
                    "%zu bytes per prototype\n",
                    file.c_str(), r.world().instances.size(), w, h, median(series[0].submit), median(series[1].submit),
                    median(series[0].cpu), median(series[1].cpu), wk.drawn, wk.gpuDraws, wk.cpuDraws, wk.sortPasses,
                    st.lodInstanceBytes, st.lodFrameBytes, st.lodPrototypeBytes);
        std::printf("[gpu-lod-scale] %s: fragments GPU path %lld, CPU path %lld; frame draw calls %zu / %zu; %zu "
                    "prototypes, level-pass geometry %zu bytes (level-4 atlases %zu)\n",
                    file.c_str(), series[0].fragments, series[1].fragments, series[0].draws, series[1].draws,
                    r.world().prototypes.size(), st.lodGeometryBytes, st.lodVolumeAtlasBytes);
        EXPECT_EQ(series[0].fragments, series[1].fragments) << file << ": the same fragments on both paths";
        work.push_back(wk);
    }
    if (scenes) return; // measured only: the asserts below need the scale scenes
    ASSERT_GE(work.size(), 2u);
    EXPECT_GT(work[1].drawn, 2 * work[0].drawn) << "the larger scene draws more trees";
    for (std::size_t i = 1; i < work.size(); ++i) {
        EXPECT_EQ(work[i].gpuDraws, work[0].gpuDraws) << "GPU path: draw calls independent of the tree count";
        // The radix sort's dispatches: two a digit and two more whatever the tree count, two
        // where every slot fits one tile (render::DrawKeySort).
        EXPECT_LE(work[i].sortPasses, 14) << "GPU path: sort dispatches bounded whatever the tree count";
    }
}

// One multi-draw per program and kind covers the trees of every prototype (LodPass's merged
// buffers, level 4's atlases): the GPU path's draw calls do not grow with the prototype count.
// One prototype against two, forced level 3 (no volumes) and auto (the volumes' tables built:
// one more draw, whatever the prototypes).
TEST_F(LodGpuGl, DrawCallsIndependentOfThePrototypeCount) {
    struct Count { std::size_t prototypes = 0, level3 = 0, autoDraws = 0; bool volumes = false; };
    std::vector<Count> counts;
    for (const char* file : {"single_simple_pine.json", "small_forest.json"}) {
        const scene::Scene s = scene::loadScene(std::string(CONIFER_TEST_SCENES "/") + file);
        render::FrameRenderer r(*shaders_, s);
        r.setWaitForLodCounts(true);
        r.setLodPath(render::FrameRenderer::LodPath::Gpu);
        render::RenderTarget target(96, 54);
        Count c;
        c.prototypes = r.world().prototypes.size();
        for (const char* level : {"3", "auto"}) {
            scene::LodSettings lod = s.lod;
            lod.level = level;
            r.setLod(lod);
            r.render(render::sceneCamera(s), target);
            ASSERT_TRUE(r.stats().gpuLod) << file;
            EXPECT_GT(r.stats().trees, 0u) << file;
            (std::string(level) == "3" ? c.level3 : c.autoDraws) = r.stats().treeDrawCalls;
        }
        c.volumes = r.lodPass()->hasTreeVolumes();
        std::printf("[gpu-lod-prototypes] %s: %zu prototypes, draw calls level 3 %zu, auto %zu\n", file, c.prototypes,
                    c.level3, c.autoDraws);
        counts.push_back(c);
    }
    ASSERT_EQ(counts.size(), 2u);
    EXPECT_EQ(counts[0].prototypes, 1u);
    EXPECT_EQ(counts[1].prototypes, 2u);
    EXPECT_EQ(counts[1].level3, counts[0].level3) << "levels 1-3: one multi-draw per program and kind for every prototype";
    EXPECT_EQ(counts[1].autoDraws, counts[0].autoDraws) << "level 4: one volume draw for every prototype";
    for (const Count& c : counts) {
        ASSERT_TRUE(c.volumes);
        // The volume draw, and the splatted sub-pixel trees' composite (lod.splat_sub_pixel).
        EXPECT_EQ(c.autoDraws, c.level3 + 2) << "level 4: one volume draw and one splat composite for every prototype";
    }
}

// Level 4's atlases (render::TreeVolumePass) put the prototypes' grids side by side, in
// shelves along z where the next grid would pass the driver's largest 3D texture: with one
// grid per shelf (CONIFER_LOD4_ATLAS_SHELF=1) the six prototypes of the stand at level 4 give
// the image of the one-shelf atlas (only the atlas coordinates' rounding may differ).
TEST_F(LodGpuGl, Level4AtlasShelvesKeepTheImage) {
    const scene::Scene s = scene::loadScene(CONIFER_TEST_SCENES "/forest_stand_100.json");
    scene::LodSettings lod = s.lod;
    lod.level = "4";
    render::RenderTarget target(160, 90);
    auto renderOnce = [&]() {
        render::FrameRenderer r(*shaders_, s);
        r.setLod(lod);
        r.setWaitForLodCounts(true);
        r.render(render::sceneCamera(s), target);
        EXPECT_TRUE(r.stats().gpuLod);
        EXPECT_EQ(r.stats().treesPerLevel[4], r.stats().trees);
        return target.read();
    };
    ::unsetenv("CONIFER_LOD4_ATLAS_SHELF");
    const image::LinearImage one = renderOnce();
    ::setenv("CONIFER_LOD4_ATLAS_SHELF", "1", 1);
    const image::LinearImage shelves = renderOnce();
    ::unsetenv("CONIFER_LOD4_ATLAS_SHELF");
    ASSERT_EQ(one.rgba.size(), shelves.rgba.size());
    double maxAbs = 0, sum = 0;
    std::size_t differ = 0;
    for (std::size_t i = 0; i < one.rgba.size(); ++i) {
        const double d = std::abs(static_cast<double>(one.rgba[i]) - static_cast<double>(shelves.rgba[i]));
        maxAbs = std::max(maxAbs, d);
        sum += one.rgba[i];
        differ += d > 0 ? 1 : 0;
    }
    std::printf("[gpu-lod-atlas] forest_stand_100 level 4, one grid per shelf: %zu of %zu channels differ, max %.6f\n",
                differ, one.rgba.size(), maxAbs);
    EXPECT_GT(sum, 0.0);
    EXPECT_LE(maxAbs, 1.0 / 255) << "the shelves' atlas reads the same cells";
}

// The tree layer without culling: level 4's crowns front to back with the "under" operator,
// then the layer over the frame, is the back-to-front "over" of the crowns, exactly but for
// float rounding (a sum in another order): on both paths, a lone tree, the 204-tree scene at
// auto and forced level 4 on a dense stand of 6 prototypes.
TEST_F(LodGpuGl, TreeLayerFrontToBackIsTheBackToFrontImage) {
    const std::vector<std::pair<std::string, std::string>> cases = {
        {"single_simple_pine.json", "4"}, {"paper_5_2_204_trees.json", "auto"}, {"paper_5_2_204_trees.json", "4"},
        {"forest_stand_100.json", "4"}};
    for (const auto& [file, level] : cases) {
        const scene::Scene s = scene::loadScene(std::string(CONIFER_TEST_SCENES "/") + file);
        render::FrameRenderer r(*shaders_, s);
        r.setWaitForLodCounts(true);
        r.setCountMarches(true);
        const render::CameraView cam = render::sceneCamera(s);
        render::RenderTarget target(240, 135);
        for (const auto path : {render::FrameRenderer::LodPath::Cpu, render::FrameRenderer::LodPath::Gpu}) {
            r.setLodPath(path);
            const std::string what = file + " level " + level + (path == render::FrameRenderer::LodPath::Cpu ? " CPU" : " GPU");
            const image::LinearImage off = renderCrowns(r, s, level, "off", cam, target);
            const long long marchesOff = r.stats().treeMarches;
            const std::size_t drawsOff = r.stats().treeDrawCalls;
            const image::LinearImage layer = renderCrowns(r, s, level, "layer", cam, target);
            const double m = maxAbsDifference(off, layer);
            // The GPU path: level 4's one draw becomes the slices' kTreeLayerSlices and the composite.
            if (path == render::FrameRenderer::LodPath::Gpu) {
                EXPECT_EQ(r.stats().treeDrawCalls, drawsOff + render::kTreeLayerSlices) << what;
            }
            std::printf("[tree-layer] %s: %zu level-4 trees, %lld marched fragments; layer vs back to front max %.2e\n",
                        what.c_str(), r.stats().treesPerLevel[4], marchesOff, m);
            ASSERT_GT(r.stats().treesPerLevel[4], 0u) << what;
            EXPECT_GT(marchesOff, 0) << what;
            EXPECT_EQ(r.stats().treeMarches, marchesOff) << what << ": the layer alone marches the same fragments";
            EXPECT_EQ(r.stats().treeMarchesCulled, 0) << what;
            // Radiance of order 1: float rounding of a few dozen blends, 1e-5 absolute.
            EXPECT_LE(m, 1e-5) << what;
        }
    }
}

// The tree layer's culling (lod/tree_volume.frag): a crown is not marched where the crowns in
// front left less than ε = TREE_OPAQUE_TRANSMITTANCE (1e-3) of the pixel, and its march stops
// where they and it leave less. What is dropped lies behind a point of the ray whose
// transmittance is below ε, so a channel moves by less than ε times the brightest radiance
// behind that point (a crown's light per covered area, the terrain, the sky). The test takes
// twice the frame's brightest channel for that radiance (a crown's light per covered area is
// its pixel's premultiplied colour over its coverage, which no pixel need reach). On the dense
// stand (forest_stand_100, 6 prototypes, forced level 4) seen along the slope fewer fragments
// march; both paths cull the same fragments, for the same image.
TEST_F(LodGpuGl, TreeLayerCullingStaysWithinItsBoundAndMarchesFewer) {
    constexpr double kEpsilon = 1e-3; // glsl/lod/tree_volume.glsl TREE_OPAQUE_TRANSMITTANCE
    // (scene, level, view, whether crowns saturate pixels there)
    const std::vector<std::tuple<std::string, std::string, std::string, bool>> cases = {
        {"forest_stand_100.json", "4", "scene", true}, {"forest_stand_100.json", "4", "grazing", true},
        {"paper_5_2_204_trees.json", "auto", "inside", false}};
    for (const auto& [file, level, view, saturates] : cases) {
        const scene::Scene s = scene::loadScene(std::string(CONIFER_TEST_SCENES "/") + file);
        render::FrameRenderer r(*shaders_, s);
        r.setWaitForLodCounts(true);
        r.setCountMarches(true);
        scene::LodSettings lod = s.lod;
        lod.level = level;
        r.setLod(lod);
        render::CameraView cam = viewOf(s, r, view == "grazing" ? "scene" : view);
        if (view == "grazing") { // low over the stand's near edge, along the crowns
            cam.eye = {0.0f, r.terrain().height(0, 40) + 8.0f, 40.0f};
            cam.target = {0.0f, r.terrain().height(0, 0) + 8.0f, 0.0f};
        }
        render::RenderTarget target(240, 135);
        long long culledOn[2] = {0, 0};
        image::LinearImage culledImage[2];
        int p = 0;
        for (const auto path : {render::FrameRenderer::LodPath::Cpu, render::FrameRenderer::LodPath::Gpu}) {
            r.setLodPath(path);
            const std::string what = file + " level " + level + " " + view + (p == 0 ? " CPU" : " GPU");
            const image::LinearImage off = renderCrowns(r, s, level, "off", cam, target);
            const long long marchesOff = r.stats().treeMarches;
            const image::LinearImage cull = renderCrowns(r, s, level, "cull", cam, target);
            const long long marchesCull = r.stats().treeMarches, culled = r.stats().treeMarchesCulled;
            double brightest = 0;
            for (float v : off.rgba) brightest = std::max(brightest, static_cast<double>(v));
            const double m = maxAbsDifference(off, cull), bound = kEpsilon * 2.0 * brightest;
            std::printf("[tree-layer] %s: %zu level-4 trees; marched fragments %lld -> %lld (%.1f %%), %lld culled; "
                        "max error %.2e, bound %.2e\n",
                        what.c_str(), r.stats().treesPerLevel[4], marchesOff, marchesCull,
                        100.0 * static_cast<double>(marchesCull) / static_cast<double>(std::max(1LL, marchesOff)), culled,
                        m, bound);
            ASSERT_GT(r.stats().treesPerLevel[4], 0u) << what;
            EXPECT_LE(m, bound) << what;
            if (saturates) {
                EXPECT_GT(culled, 0) << what;
                EXPECT_LT(marchesCull, marchesOff) << what;
            }
            culledOn[p] = culled;
            culledImage[p] = cull;
            ++p;
        }
        // The same slices in the same order on both paths: the same fragments culled.
        EXPECT_EQ(culledOn[0], culledOn[1]) << file << " " << level << " " << view;
        EXPECT_LE(maxAbsDifference(culledImage[0], culledImage[1]), 1e-6) << file << " " << level << " " << view;
    }
}
