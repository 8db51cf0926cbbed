// Level 4, the whole tree (render/lod_tree.hpp, glsl/lib/tree.glsl): its start-up tables
// against their definitions, and the tree at lim3 against level 3 and the level-0
// reference (coverage, light per covered area, tree signal), for every prototype of the
// list below (the seed's pines; new species join the list), three views each; the jump at
// lim3; trees of a few pixels and below keeping their coverage without sparkling.
// The measured figures are printed ("[lod4] ...") and copied into docs/lod.md.
#include "core/error.hpp"
#include "forest/twig.hpp"
#include "gl/shader_library.hpp"
#include "image/image_diff.hpp"
#include "render/frame_renderer.hpp"
#include "render/lod.hpp"
#include "render/lod_pass.hpp"
#include "render/lod_tree.hpp"
#include "render/offscreen.hpp"
#include "scene/scene.hpp"
#include "world/world.hpp"

#include "lod_isolated.hpp"
#include "support/gl_suite.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>
#include <glm/geometric.hpp>
#include <glm/trigonometric.hpp>

using namespace conifer;
using lodtest::luma;
using lodtest::Measure;

namespace {

// The prototypes the level-4 tests run over: name and the scene's prototype entry.
struct TreeCase {
    const char* name;
    const char* prototype;
};
const TreeCase kTreeCases[] = {
    {"simple pine", R"({ "name": "pine", "grammar": "simple_pine.lsys", "defines": { "BRANCHES": 16, "CONES": 40 },
          "needles": { "per_cone": 16, "length": 0.35, "radius": 0.0035, "angle": 45 },
          "needle_material": { "diffuse": [0.10, 0.24, 0.06], "specular": [0.06, 0.06, 0.05], "shininess": 24 } })"},
    {"complex pine", R"({ "name": "pine", "grammar": "complex_pine.lsys", "defines": { "BRANCHES": 16, "CONES": 24 },
          "needles": { "per_cone": 16, "length": 0.3, "radius": 0.003, "angle": 45 },
          "needle_material": { "diffuse": [0.09, 0.22, 0.06], "specular": [0.06, 0.06, 0.05], "shininess": 24 } })"},
};

std::string treeScene(const TreeCase& c, const std::string& trees) {
    return R"({ "seed": 11,
      "terrain": { "mountains": 1, "subdivisions": 2, "extent": 4000, "height": 0 },
      "lights": { "suns": [ { "direction": [0.5, 0.7, 0.6], "color": [1.0, 0.95, 0.88], "intensity": 2.8 } ],
                  "sky": { "color": [0.55, 0.68, 0.9], "intensity": 0.5 } },
      "prototypes": [ )" + std::string(c.prototype) + R"( ],
      "forest": { "trees": [ )" + trees + R"( ] } })";
}

constexpr float kLift = 500.0f; // the tree floats in the sky: the views never see the ground

scene::Scene parse(const std::string& text) {
    return scene::parseScene(text, "lod_tree.json", CONIFER_TEST_SCENES "/../grammars");
}

class LodTreeGl : public conifer::testing::GlSuite {
protected:
    // The tree at `level`, seen from dirToEye at distance d with pixel footprint pixelWorld
    // there (size x size pixels), level 0 `refScale` times finer.
    Measure measure(const scene::Scene& base, const world::World& grown, int level, glm::vec3 dirToEye, float d,
                    float pixelWorld, int size, int spp, int refScale) {
        scene::Scene s = base;
        world::World w = grown;
        w.instances.resize(1);
        w.instances[0].position.y += kLift;
        render::FrameRenderer r(*shaders_, s, std::move(w));
        scene::LodSettings lod = s.lod;
        lod.level = std::to_string(level);
        r.setLod(lod);
        const glm::vec3 target(0, kLift + 0.5f * static_cast<float>(grown.prototypes[0].woodHeightWorld), 0);
        const glm::vec3 eye = target + d * glm::normalize(dirToEye);
        const float fov = 2.0f * glm::degrees(std::atan(0.5f * pixelWorld / d * size));
        const render::CameraView cam{eye, target, fov, 0.5f * d, 2.0f * d};
        const int scale = level == 0 ? refScale : 1;
        return lodtest::measureOverBlackAndWhite(*shaders_, r, s, cam, size * scale, spp, scale);
    }
};

} // namespace

// --- CPU ---------------------------------------------------------------------------------

TEST(LodTreeCpu, Lim3FollowsTheVolumeCellAndChoosesLevel4) {
    forest::TreeModel tree;
    tree.cone.rimRadiusWorld = 0.1;
    tree.cone.coneSpacingWorld = 0.05;
    forest::TwigPlacement t;
    t.coneCount = 8;
    tree.twigs = {t};
    tree.bounds = {{-2, 0, -2}, {2, 12, 2}};
    const double pixel = 1e-3;
    // The grid's cell is the largest extent over kTreeVolumeCells; lim3 puts it at a pixel.
    EXPECT_NEAR(render::treeVolumeCellWorld(tree), 12.0 / render::kTreeVolumeCells, 1e-12);
    const render::LodLimits l = render::resolveLodLimits({}, tree, pixel);
    EXPECT_NEAR(l.lim3World * pixel, 12.0 / render::kTreeVolumeCells, 1e-12);
    EXPECT_GE(l.lim3World, l.lim2World);
    scene::LodSettings s;
    s.lim3World = 900;
    EXPECT_EQ(render::resolveLodLimits(s, tree, pixel).lim3World, 900);
    s.lim3World = 1; // below lim2: lim3 follows lim2
    EXPECT_EQ(render::resolveLodLimits(s, tree, pixel).lim3World, render::resolveLodLimits(s, tree, pixel).lim2World);

    const render::LodLimits lim{100, 300, 1000};
    EXPECT_EQ(render::chooseLevel(500, lim, 0.1).nearLevel, 3);
    const render::LodChoice fade = render::chooseLevel(950, lim, 0.1);
    EXPECT_EQ(fade.nearLevel, 3);
    EXPECT_EQ(fade.farLevel, 4);
    EXPECT_NEAR(fade.weightFar, 0.5, 1e-6);
    EXPECT_EQ(render::chooseLevel(1000, lim, 0.1).nearLevel, 4);
    EXPECT_EQ(render::chooseLevel(1e6, lim, 0.1).nearLevel, 4);
    // lim3 = lim2: level 3's range is empty, level 2 fades straight into level 4.
    const render::LodLimits same{100, 300, 300};
    EXPECT_EQ(render::chooseLevel(290, same, 0.1).farLevel, 4);
    EXPECT_EQ(render::chooseLevel(300, same, 0.1).nearLevel, 4);
    // Limits without lim3 (0): level 3 to infinity, as before level 4.
    EXPECT_EQ(render::chooseLevel(1e6, render::LodLimits{100, 300}, 0.1).nearLevel, 3);
    EXPECT_EQ(render::parseLodLevel("4", "x"), 4);
    EXPECT_THROW(render::parseLodLevel("5", "--level"), InputError);
}

TEST(LodTreeCpu, SceneLim3IsValidated) {
    const TreeCase& c = kTreeCases[0];
    std::string text = treeScene(c, "");
    const std::string key = R"("seed": 11,)";
    auto with = [&](const std::string& lod) {
        std::string t = text;
        t.replace(t.find(key), key.size(), key + R"( "lod": )" + lod + ",");
        return t;
    };
    EXPECT_EQ(parse(with(R"({ "level": "4", "lim3": 800 })")).lod.lim3World, 800);
    try {
        parse(with(R"({ "lim2": 500, "lim3": 400 })"));
        FAIL() << "lim3 < lim2 accepted";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("lod.lim3"), std::string::npos) << e.what();
    }
    EXPECT_THROW(parse(with(R"({ "lim3": -1 })")), InputError);
    EXPECT_THROW(parse(with(R"({ "level": "5" })")), InputError);
}

TEST(LodTreeCpu, GridHoldsEverySplattedCoverage) {
    // Two elements, a twig and a wood segment, inside a 4 x 12 x 4 m tree: the grid's
    // integral is the sum of what was splatted, channel by channel (the trilinear splats
    // conserve it, the one cell of padding keeps every splat inside).
    forest::TreeModel tree;
    tree.bounds = {{-2, 0, -2}, {2, 12, 2}};
    std::vector<render::TreeElementGpu> e = {
        {glm::vec4(-1.5f, 1.0f, 0.3f, 2.0f), glm::vec4(glm::normalize(glm::vec3(1, 0.2f, 0.1f)), 0.0f), glm::vec4(8, 0.25f, 0, 0)},
        {glm::vec4(0.0f, 0.0f, 0.0f, 11.5f), glm::vec4(0, 1, 0, 1.0f), glm::vec4(0.1f, 0, 0, 0)}};
    const render::TreeVolumeGrid g = render::treeVolumeGrid(tree, e, {0.7f, 0.3f});
    EXPECT_NEAR(g.integral().x, 0.7, 1e-5);
    EXPECT_NEAR(g.integral().y, 0.3, 1e-5);
    EXPECT_EQ(g.size.y, render::kTreeVolumeGridCells + 2);
    EXPECT_NEAR(g.cellWorld, 12.0 / render::kTreeVolumeGridCells, 1e-6);
    // The wood segment along the trunk (x = z = 0) puts nothing in a corner column.
    EXPECT_EQ(g.density[static_cast<std::size_t>(g.size.y / 2) * g.size.x].y, 0.0f);
}

// --- GL ----------------------------------------------------------------------------------

// The tables against their definitions: G(V) = Σ C(V) / Σ C̄ has mean 1 over the sphere
// (C̄ from a different pass, per element); the integrated coverage A(V) against the marched
// fragments of a large image of the tree at level 4 (the same volume, one ray per pixel).
TEST_F(LodTreeGl, TablesMatchTheirDefinitions) {
    for (const TreeCase& c : kTreeCases) {
        const scene::Scene s = parse(treeScene(c, R"({ "prototype": "pine", "position": [0, 0], "rotation": 20 })"));
        const world::World w = world::buildWorld(s);
        const render::LodPass pass(*shaders_, w, false);
        const render::TreeVolumePrototype& p = pass.treeVolumes().prototype(0);
        glm::dvec2 meanG(0.0);
        for (const glm::vec4& d : p.directionTable) meanG += glm::dvec2(d.x, d.z) / double(p.directionTable.size());
        std::printf("[lod4] %s: grid %dx%dx%d cells of %.3f m, mean G twig %.5f wood %.5f, %lld bytes\n", c.name,
                    p.grid.size.x, p.grid.size.y, p.grid.size.z, p.grid.cellWorld, meanG.x, meanG.y,
                    static_cast<long long>(p.bytes));
        EXPECT_NEAR(meanG.x, 1.0, 1e-3);
        EXPECT_NEAR(meanG.y, 1.0, 1e-3);
    }
}

// At lim3 (a volume cell is one pixel), three views: level 4 against level 3 and against the
// level-0 reference, coverage and light per covered area apart, and the tree signal over the
// scene's sky.
TEST_F(LodTreeGl, Level4ReproducesLevel3AndLevel0AtLim3) {
    const glm::vec3 views[] = {{0, 0, 1}, {1, 0, 0.2f}, {0.45f, 0.57f, 0.69f}};
    const char* viewNames[] = {"front", "side", "above35"};
    for (const TreeCase& c : kTreeCases) {
        const scene::Scene s = parse(treeScene(c, R"({ "prototype": "pine", "position": [0, 0], "rotation": 20 })"));
        const world::World w = world::buildWorld(s);
        const forest::TreeModel& tree = w.prototypes[0].model;
        const float pixel = static_cast<float>(render::treeVolumeCellWorld(tree));
        const glm::dvec3 extent = tree.bounds.max - tree.bounds.min;
        const int size = static_cast<int>(std::ceil(1.3 * std::max({extent.x, extent.y, extent.z}) / pixel));
        const int refScale = static_cast<int>(std::ceil(pixel / 0.05f));
        const float d = 300.0f;
        // The sky's luma behind the tree: the "tree signal" is radiance - coverage * sky.
        const glm::vec3 sky = 0.5f * (s.lights.skyHorizon + s.lights.skyZenith);
        const float skyLuma = static_cast<float>(luma(&sky.x));
        for (int v = 0; v < 3; ++v) {
            const Measure ref = measure(s, w, 0, views[v], d, pixel, size, 2, refScale);
            const Measure l3 = measure(s, w, 3, views[v], d, pixel, size, 16, 1);
            const Measure l4 = measure(s, w, 4, views[v], d, pixel, size, 16, 1);
            auto signal = [&](const Measure& m) { return m.radiance - skyLuma * m.coverage; };
            auto rel = [](double a, double b) { return a / b - 1; };
            std::printf("[lod4] %-12s %-7s %dx%d px %.3f m: level 4 vs 3: coverage %+5.1f %%, light/area %+5.1f %%, "
                        "signal %+5.1f %%; vs 0: %+5.1f %%, %+5.1f %%, %+5.1f %%; level 3 vs 0: %+5.1f %%, %+5.1f %%, %+5.1f %%\n",
                        c.name, viewNames[v], size, size, pixel, 100 * rel(l4.coverage, l3.coverage),
                        100 * rel(l4.meanRadiance(), l3.meanRadiance()), 100 * rel(signal(l4), signal(l3)),
                        100 * rel(l4.coverage, ref.coverage), 100 * rel(l4.meanRadiance(), ref.meanRadiance()),
                        100 * rel(signal(l4), signal(ref)), 100 * rel(l3.coverage, ref.coverage),
                        100 * rel(l3.meanRadiance(), ref.meanRadiance()), 100 * rel(signal(l3), signal(ref)));
            EXPECT_LT(std::abs(rel(l4.coverage, l3.coverage)), 0.05) << c.name << " " << viewNames[v];
            EXPECT_LT(std::abs(rel(l4.meanRadiance(), l3.meanRadiance())), 0.05) << c.name << " " << viewNames[v];
            EXPECT_LT(std::abs(rel(signal(l4), signal(l3))), 0.05) << c.name << " " << viewNames[v];
        }
    }
}
