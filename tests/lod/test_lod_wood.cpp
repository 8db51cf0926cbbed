// Lone trees at low resolution (issue #16): the species scenes at 320x180, each level and auto
// at one sample against level 0 at 8 jittered samples, by the bench's tree signal
// (src/bench/tree_metrics.hpp: sum of luma(image) - luma(image without trees), each image
// against the background of its own sample count). The wood of a lone tree is mostly thinner
// than a pixel there (branches of 1-3 cm at 0.16 m pixels), so the wood's sub-pixel coverage
// weighs. The suite renders the tree at auto and the wood alone at each level;
// CONIFER_LOD_WOOD_DECOMPOSE=1 the tree at each level, the needles alone and the wood by axis order,
// CONIFER_LOD_WOOD_PART=trunk (tree, wood, needles, order1, order2) only that part, and
// CONIFER_LOD_WOOD_IMAGES=dir writes each image there.
#include "tree_signal.hpp"
#include "gl/shader_library.hpp"
#include "image/image_file.hpp"
#include "render/frame_renderer.hpp"
#include "render/offscreen.hpp"
#include "scene/scene.hpp"
#include "world/world.hpp"

#include "support/gl_suite.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <ostream>
#include <string>
#include <vector>

using namespace conifer;

namespace {

using lodtest::treeSignal; // tests/lod/tree_signal.hpp

struct LoneTree {
    const char* scene;
    double maxSignal; // |tree signal error| of auto and of the wood at levels 1-3 (issue #16: 5 %)
};
void PrintTo(const LoneTree& t, std::ostream* os) { *os << t.scene; }

const LoneTree kLoneTrees[] = {{"scots_pine.json", 0.05}, {"norway_spruce.json", 0.05}};

class LodWoodGl : public conifer::testing::GlSuite, public ::testing::WithParamInterface<LoneTree> {
protected:
    // The scene's tree (its model edited by `part`) at `level`, width x height at `spp`.
    image::LinearImage render(const scene::Scene& s, const std::function<void(forest::TreeModel&)>& part,
                              const std::string& level, int width, int height, int spp) {
        world::World w = world::buildWorld(s);
        if (part)
            for (world::Prototype& p : w.prototypes) part(p.model);
        render::FrameRenderer r(*shaders_, s, std::move(w));
        scene::LodSettings lod = s.lod;
        lod.level = level;
        r.setLod(lod);
        render::Supersampler ss(*shaders_);
        return ss.render(r, render::sceneCamera(s), width, height, spp);
    }
};

} // namespace

TEST_P(LodWoodGl, LoneTreeAtLowResolutionKeepsItsTreeSignal) {
    const LoneTree& t = GetParam();
    const scene::Scene s = scene::loadScene(std::string(CONIFER_TEST_SCENES "/") + t.scene);
    scene::Scene empty = s;
    empty.forest.trees.clear();
    const int w = 320, h = 180, refSpp = 8;
    const image::LinearImage bgRef = render(empty, {}, "0", w, h, refSpp);
    const image::LinearImage bg = render(empty, {}, "0", w, h, 1);
    struct Part {
        const char* name;
        std::function<void(forest::TreeModel&)> edit;
    };
    std::vector<Part> parts = {{"tree", {}}, {"wood", [](forest::TreeModel& m) { m.twigs.clear(); }}};
    const bool decompose = std::getenv("CONIFER_LOD_WOOD_DECOMPOSE") || std::getenv("CONIFER_LOD_WOOD_PART");
    if (decompose) {
        parts.push_back({"needles", [](forest::TreeModel& m) { m.segments.clear(); }});
        // The wood by axis order: the trunk (mostly at least a pixel wide here: an opaque core
        // and blended edges) and the branches (thinner than a pixel, blended).
        for (int order = 0; order <= 2; ++order) {
            static const char* names[] = {"trunk", "order1", "order2"};
            parts.push_back({names[order], [order](forest::TreeModel& m) {
                                 m.twigs.clear();
                                 std::erase_if(m.segments, [&](const forest::BranchSegment& b) { return b.order != order; });
                             }});
        }
    }
    const char* only = std::getenv("CONIFER_LOD_WOOD_PART");
    for (const Part& part : parts) {
        if (only && std::string(only) != part.name) continue;
        const double ref = treeSignal(render(s, part.edit, "0", w, h, refSpp), bgRef);
        ASSERT_LT(ref, 0.0) << "the tree darkens the image";
        for (const char* level : {"0", "1", "2", "3", "auto"}) {
            // The parts of the wood are drawn alike at levels 1-3: level 2 stands for them.
            const bool woodPart = part.name != std::string("tree") && part.name != std::string("needles") &&
                                  part.name != std::string("wood");
            if (woodPart && level != std::string("0") && level != std::string("2")) continue;
            // The suite renders what it asserts (level 0 at 8 spp is most of the time): the
            // whole tree at auto, the wood at every level.
            if (!decompose && part.name == std::string("tree") && level != std::string("auto")) continue;
            const image::LinearImage img = render(s, part.edit, level, w, h, 1);
            if (const char* dir = std::getenv("CONIFER_LOD_WOOD_IMAGES"))
                image::writeImage(std::string(dir) + "/" + part.name + "_" + level + ".png", img, {});
            const double sig = treeSignal(img, bg);
            const double rel = sig / ref - 1;
            std::printf("[lod-wood] %s %-7s level %-4s: tree signal %+6.1f %% (%.2f against %.2f)\n", t.scene, part.name,
                        level, 100 * rel, sig, ref);
            // Asserted: auto on the whole tree (issue #16: within 5 % of level 0 here), and the
            // wood alone at levels 1-3 (one wood program for all three). Levels 1 and 3 of the
            // whole tree are printed: at 320x180 the needles (0.01 px) and twigs are far below
            // where auto uses those levels (render/lod.hpp), and their coverage is levels 1 and
            // 3's own (docs/lod-accuracy.md).
            const std::string name = part.name;
            if ((name == "tree" && level == std::string("auto")) || (name == "wood" && level != std::string("0"))) {
                EXPECT_LT(std::abs(rel), t.maxSignal) << name << " level " << level;
            }
        }
    }
}

INSTANTIATE_TEST_SUITE_P(Species, LodWoodGl, ::testing::ValuesIn(kLoneTrees),
                         [](const ::testing::TestParamInfo<LoneTree>& i) {
                             std::string n = i.param.scene;
                             return n.substr(0, n.find('.'));
                         });
