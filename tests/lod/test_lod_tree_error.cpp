// Where the whole tree's error at levels 1-3 comes from (issue #5): coverage and mean
// radiance per covered area of level k against level 0, measured apart (the view rendered
// over a black and over a white sky, as tests/lod/test_lod_isolated), for nested subjects of
// the real trees: one twig of the tree, one whorl of twigs, all the needles without the wood,
// the wood alone, and the whole tree; the simple and the complex pine; three view directions.
// Each level is seen at the pixel footprint where tests/lod/test_lod uses it (0.216, 0.575,
// 1.725 m: the tree 1.15 x its height over 64, 24, 8 pixels at 60 m). The figures are printed
// ("[lod-err] ...") and tabulated in docs/lod-accuracy.md. The suite runs the whole tree only;
// CONIFER_LOD_DECOMPOSE=1 ./build/tests/lod/test_lod_tree_error runs every subject (~3 min),
// CONIFER_LOD_LEVEL=k only level k.
#include "core/error.hpp"
#include "forest/twig.hpp"
#include "gl/shader_library.hpp"
#include "platform/gl_context.hpp"
#include "render/frame_renderer.hpp"
#include "render/crown_overlap.hpp"
#include "render/lod.hpp"
#include "render/offscreen.hpp"
#include "scene/scene.hpp"
#include "world/world.hpp"

#include "lod_isolated.hpp"
#include "support/gl_suite.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <glm/geometric.hpp>
#include <glm/gtc/constants.hpp>
#include <glm/trigonometric.hpp>
#include <iterator>
#include <ostream>
#include <string>

using namespace conifer;

namespace {

// The prototypes every whole-tree test runs on: the seed's two pines of
// assets/scenes/single_{simple,complex}_pine.json, and the species of assets/grammars (young
// trees, AGE 10, to keep level 0 within seconds; docs/species.md), with tests/lod's
// lights. `twigsPerWhorl` groups the "one whorl" subject (CONIFER_LOD_DECOMPOSE=1).
struct LodPrototype {
    const char* name;
    const char* json;
    std::size_t twigsPerWhorl;
    // The pixel footprints of each level are the seed pine's (0.216, 0.575, 1.725 m, where
    // auto uses the levels on it) times this: the prototype's cone radius R = l sin(phi) over
    // the simple pine's (0.35 sin 45 deg), so that each level sees cones of the same size in
    // pixels as on the seed's pines, i.e. where auto would use it (render/lod.hpp).
    double pixelScale;
    // Per level: the goal of issue #16 (5 %) where it is met, else a regression guard at the
    // measured worst (docs/lod-accuracy.md). Level 1 with the strip overlap table: simple
    // +2.9 %, complex +8.1 % (front; its whorls' order-2 twigs in one plane), Scots +1.5 %,
    // spruce +2.3 % (before: +14 %, +16 %, ...). Level 1's footprint here (needles 0.03 px) is
    // the old lim1's; auto draws level 1 only down to 0.4 px needles, where
    // Level1AtLim1MatchesLevel0 below asserts 5 % on every tree.
    // Levels 2 and 3 with the crown overlap table
    // (render/crown_overlap.hpp; before: up to +15 % and +42 %): level 2 within -4.3 … +4.1 % on
    // all four; level 3 simple -2.4 … +1.7 %, spruce +1.8 … +3.7 %, the Scots pine -0.2 / +1.6 /
    // +0.4 % with the table's azimuth cells (+6.5 % above35 azimuth-averaged: its young crown is
    // not the same all round), and one loosened: the complex pine +5.6 % (front; +3.5 / +2.6 %
    // side / above). Not its twig table (within 1.1 % of the exact union at that twig's view,
    // and level 0's own twig over its cones is 0.495 against the table's 0.502): the crown
    // table's model puts the layered composite within 1 % of its resolved union there, and the
    // GL image differs from both sums, level 0 ~4 % below the model's union and level 3 ~2 %
    // above its layered composite (docs/lod-accuracy.md).
    double maxTreeCoverage[4];
    double maxTreeRadiance;    // of the tree's mean radiance, every level (docs/species.md)
};
const LodPrototype kLodPrototypes[] = {
    {"simple_pine",
     R"({ "name": "pine", "grammar": "simple_pine.lsys", "defines": { "BRANCHES": 16, "CONES": 40 },
          "needles": { "per_cone": 16, "length": 0.35, "radius": 0.0035, "angle": 45 },
          "needle_material": { "diffuse": [0.10, 0.24, 0.06], "specular": [0.06, 0.06, 0.05], "shininess": 24 } })",
     4,
     1.0,
     {0, 0.05, 0.05, 0.05},
     0.08},
    {"complex_pine",
     R"({ "name": "pine", "grammar": "complex_pine.lsys", "defines": { "BRANCHES": 16, "CONES": 24 },
          "needles": { "per_cone": 16, "length": 0.3, "radius": 0.003, "angle": 45 },
          "needle_material": { "diffuse": [0.09, 0.22, 0.06], "specular": [0.06, 0.06, 0.05], "shininess": 24 } })",
     12,
     1.0,
     {0, 0.10, 0.05, 0.07},
     0.08},
    {"scots_pine",
     R"({ "name": "pine", "grammar": "scots_pine.lsys", "seed": 3, "defines": { "AGE": 10, "CROWN_RATIO": 0.9 },
          "needles": { "per_cone": 16, "length": 0.055, "radius": 0.0009, "angle": 40, "cone_spacing": 0.011 },
          "needle_material": { "diffuse": [0.07, 0.15, 0.07], "specular": [0.05, 0.06, 0.05], "shininess": 20 } })",
     40,
     0.055 * 0.6428 / (0.35 * 0.7071),
     {0, 0.05, 0.05, 0.05},
     0.08},
    {"norway_spruce",
     R"({ "name": "pine", "grammar": "norway_spruce.lsys", "seed": 3, "defines": { "AGE": 10, "CROWN_RATIO": 1 },
          "needles": { "per_cone": 16, "length": 0.025, "radius": 0.0006, "angle": 60, "cone_spacing": 0.01 },
          "needle_material": { "diffuse": [0.035, 0.10, 0.045], "specular": [0.05, 0.06, 0.05], "shininess": 24 } })",
     40,
     0.025 * 0.8660 / (0.35 * 0.7071),
     {0, 0.05, 0.05, 0.05},
     0.08}, // level 1 radiance measured -6.8 %
};

void PrintTo(const LodPrototype& p, std::ostream* os) { *os << p.name; }

std::string prototypeScene(const LodPrototype& p) {
    return R"({ "seed": 11,
      "terrain": { "mountains": 1, "subdivisions": 2, "extent": 4000, "height": 0 },
      "lights": { "suns": [ { "direction": [0.5, 0.7, 0.6], "color": [1.0, 0.95, 0.88], "intensity": 2.8 } ],
                  "sky": { "color": [0.55, 0.68, 0.9], "intensity": 0.5 } },
      "prototypes": [ )" + std::string(p.json) + R"( ],
      "forest": { "trees": [ { "prototype": "pine", "position": [0, 0], "rotation": 20 } ] } })";
}

// The tree floats this high above the flat ground: the views never see the ground.
constexpr float kLift = 500.0f;

using lodtest::Measure;

class LodTreeErrorGl : public conifer::testing::GlSuite, public ::testing::WithParamInterface<LodPrototype> {
protected:
    // `model` (a part of the pine) at `level`, pixel footprint `pixelWorld` at distance d from
    // the tree's centre along dirToEye; level 0 rendered `refScale` times finer.
    Measure measure(const scene::Scene& base, const world::World& grown, const forest::TreeModel& model, int level,
                    glm::vec3 dirToEye, float d, float pixelWorld, int size, int spp, int refScale) {
        scene::Scene s = base;
        world::World w = grown;
        w.prototypes[0].model = model;
        w.instances.resize(1);
        w.instances[0].position.y += kLift;
        render::FrameRenderer r(*shaders_, s, std::move(w));
        scene::LodSettings lod = s.lod;
        lod.level = std::to_string(level);
        r.setLod(lod);
        const glm::vec3 target = glm::vec3(0, kLift + 0.5f * static_cast<float>(grown.prototypes[0].woodHeightWorld), 0);
        const glm::vec3 eye = target + d * glm::normalize(dirToEye);
        const float fov = 2.0f * glm::degrees(std::atan(0.5f * pixelWorld / d * size));
        // Near plane at d/2 (tests/lod/test_lod_isolated: a near plane far in front of the
        // tree keeps level 0's needles from z-fighting).
        const render::CameraView cam{eye, target, fov, 0.5f * d, 2.0f * d};
        const int scale = level == 0 ? refScale : 1;
        return lodtest::measureOverBlackAndWhite(*shaders_, r, s, cam, size * scale, spp, scale);
    }
};

struct Subject {
    const char* name;
    std::function<forest::TreeModel(const forest::TreeModel&)> part;
};

forest::TreeModel onlyTwigs(const forest::TreeModel& t, std::size_t first, std::size_t count, bool wood) {
    forest::TreeModel m = t;
    if (!wood) m.segments.clear();
    m.twigs.assign(t.twigs.begin() + static_cast<std::ptrdiff_t>(std::min(first, t.twigs.size())),
                   t.twigs.begin() + static_cast<std::ptrdiff_t>(std::min(first + count, t.twigs.size())));
    return m;
}

} // namespace

TEST_P(LodTreeErrorGl, DecomposeTheTreeErrorByLevelAndSubject) {
    const glm::vec3 views[] = {{0, 0, 1}, {1, 0, 0.2f}, {0.45f, 0.57f, 0.69f}};
    const char* viewNames[] = {"front", "side", "above35"};
    const LodPrototype& proto = GetParam();
    const float k = static_cast<float>(proto.pixelScale);
    const float pixel[4] = {0, 0.216f * k, 0.575f * k, 1.725f * k};
    const bool decompose = std::getenv("CONIFER_LOD_DECOMPOSE") != nullptr;
    const char* protoName = proto.name;
    {
        const scene::Scene s = scene::parseScene(prototypeScene(proto), "tree_error.json", CONIFER_TEST_SCENES "/../grammars");
        const world::World w = world::buildWorld(s);
        const forest::TreeModel& tree = w.prototypes[0].model;
        const std::size_t mid = tree.twigs.size() / 3;
        const std::size_t whorl = proto.twigsPerWhorl;
        const Subject subjects[] = {
            {"one cone", [&](const forest::TreeModel& t) {
                 forest::TreeModel m = onlyTwigs(t, mid, 1, false);
                 // The middle cone of the twig, where it is on the branch.
                 const int k = m.twigs[0].coneCount / 2;
                 m.twigs[0].base += m.twigs[0].axis * (k * forest::twigConeSpacingWorld(t.cone, m.twigs[0]));
                 m.twigs[0].coneCount = 1;
                 return m;
             }},
            {"one twig", [&](const forest::TreeModel& t) { return onlyTwigs(t, mid, 1, false); }},
            {"one whorl", [&](const forest::TreeModel& t) { return onlyTwigs(t, mid - mid % whorl, whorl, false); }},
            {"needles", [&](const forest::TreeModel& t) { return onlyTwigs(t, 0, t.twigs.size(), false); }},
            {"wood", [&](const forest::TreeModel& t) { return onlyTwigs(t, 0, 0, true); }},
            {"tree", [&](const forest::TreeModel& t) { return t; }}};
        const float height = static_cast<float>(w.prototypes[0].woodHeightWorld);
        std::printf("[lod-err] %s: %zu twigs, %zu segments, height %.1f m, twig %zu: %d cones, dh %.4f m\n",
                    protoName, tree.twigs.size(), tree.segments.size(), height, mid,
                    tree.twigs[mid].coneCount, forest::twigConeSpacingWorld(tree.cone, tree.twigs[mid]));
        for (const Subject& sub : subjects) {
            // The whole decomposition takes ~3 min on llvmpipe: the suite measures the tree,
            // CONIFER_LOD_DECOMPOSE=1 every subject (docs/lod-accuracy.md).
            if (!decompose && std::string(sub.name) != "tree") continue;
            const forest::TreeModel part = sub.part(tree);
            const auto sizeAt = [&](int level) { return std::max(4, static_cast<int>(std::ceil(1.15f * height / pixel[level]))); };
            for (int v = 0; v < 3; ++v) {
                // One level-0 reference a view serves the three levels: rendered at the finest of
                // their footprints (level 1's pixel over its refScale, 0.027 k, against 0.029 k and
                // 0.030 k for levels 2 and 3) over level 1's field, which holds the tree as
                // theirs do. Its sums are in level 1's pixels: times (pixel[1] / pixel[level])^2
                // in a level's. A cone or a twig alone gets few level-0 samples (a cone ~120
                // at 4 spp): 16 spp there.
                const bool small = std::string(sub.name).rfind("one ", 0) == 0;
                const int refScale = static_cast<int>(std::ceil(pixel[1] / (0.03f * k)));
                const Measure ref1 = measure(s, w, part, 0, views[v], 60, pixel[1], sizeAt(1), small ? 16 : 4, refScale);
                for (int level = 1; level <= 3; ++level) {
                    // CONIFER_LOD_LEVEL=k: only level k (a decomposition of one level).
                    if (const char* only = std::getenv("CONIFER_LOD_LEVEL"); only && std::atoi(only) != level) continue;
                    const int size = sizeAt(level);
                    const double toLevel = double(pixel[1]) * pixel[1] / (double(pixel[level]) * pixel[level]);
                    const Measure ref{ref1.coverage * toLevel, ref1.radiance * toLevel};
                    const Measure lv = measure(s, w, part, level, views[v], 60, pixel[level], size, 16, 1);
                    std::printf("[lod-err] %-13s %-9s %-7s level %d: coverage %+6.1f %%, mean radiance %+6.1f %%, "
                                "premultiplied %+6.1f %% (ref %.2f px, mean %.4f)\n", protoName,
                                sub.name, viewNames[v], level, 100 * (lv.coverage / ref.coverage - 1),
                                100 * (lv.meanRadiance() / ref.meanRadiance() - 1), 100 * (lv.radiance / ref.radiance - 1),
                                ref.coverage, ref.meanRadiance());
                    EXPECT_GT(ref.coverage, 0.0);
                    EXPECT_TRUE(std::isfinite(lv.coverage) && std::isfinite(lv.radiance));
                    const double cov = lv.coverage / ref.coverage - 1, rad = lv.meanRadiance() / ref.meanRadiance() - 1;
                    const std::string name = sub.name;
                    // Regression guards at the measured worst (docs/lod-accuracy.md) plus a margin.
                    // Mean radiance per covered area: every level within a few % of the needles'
                    // on the tree (level 3 was -15 … -30 % with the medium's self-shadowing).
                    if (name == "tree" || name == "needles") {
                        EXPECT_LT(std::abs(rad), proto.maxTreeRadiance) << name << " level " << level;
                    }
                    if (name == "wood") {
                        EXPECT_LT(std::abs(rad), 0.03) << name << " level " << level;
                    }
                    // Coverage of the whole tree (levels 2, 3: twigs of one whorl, and twigs and
                    // wood, as independent layers, were <= 17.5 %, <= 47.9 % on the complex pine
                    // seen horizontally before the crown overlap table; per prototype above).
                    if (name == "tree") {
                        EXPECT_LT(std::abs(cov), proto.maxTreeCoverage[level]) << "level " << level;
                    }
                }
            }
        }
    }
}

// Level 1 where auto uses it (issue #16: each level at its switch distance): at lim1, where a
// needle is kLevel1NeedlePixels (0.4 px) wide and level 1 its thinnest, the whole tree's
// coverage and light per covered area against level 0 (4 spp at the same pixels: the needles
// are 0.4 px wide, ~10^5 of them, so the sums over the tree converge), three views; asserted
// 5 % (issue #16) but the spruce's light (below).
// CONIFER_LOD_LIM1_SCALE=k measures at k times that pixel (k = 1 / 0.4 / 0.1 ...).
TEST_P(LodTreeErrorGl, Level1AtLim1MatchesLevel0) {
    const glm::vec3 views[] = {{0, 0, 1}, {1, 0, 0.2f}, {0.45f, 0.57f, 0.69f}};
    const char* viewNames[] = {"front", "side", "above35"};
    const LodPrototype& proto = GetParam();
    const scene::Scene s = scene::parseScene(prototypeScene(proto), "tree_error.json", CONIFER_TEST_SCENES "/../grammars");
    const world::World w = world::buildWorld(s);
    const forest::TreeModel& tree = w.prototypes[0].model;
    const float height = static_cast<float>(w.prototypes[0].woodHeightWorld);
    const char* scaleText = std::getenv("CONIFER_LOD_LIM1_SCALE");
    const float scale = scaleText ? static_cast<float>(std::atof(scaleText)) : 1.0f;
    const float pixel = scale * static_cast<float>(2.0 * tree.needles.needleRadiusWorld / render::kLevel1NeedlePixels);
    const int size = static_cast<int>(std::ceil(1.15f * height / pixel));
    for (int v = 0; v < 3; ++v) {
        const Measure ref = measure(s, w, tree, 0, views[v], 60, pixel, size, 4, 1);
        const Measure lv = measure(s, w, tree, 1, views[v], 60, pixel, size, 4, 1);
        const double cov = lv.coverage / ref.coverage - 1, rad = lv.meanRadiance() / ref.meanRadiance() - 1;
        std::printf("[lod-err] %-13s tree %-7s level 1 at lim1 x %.2f (%dx%d, pixel %.4f m): coverage %+6.1f %%, "
                    "mean radiance %+6.1f %% (ref %.0f px, mean %.4f)\n", proto.name, viewNames[v], scale, size, size,
                    pixel, 100 * cov, 100 * rad, ref.coverage, ref.meanRadiance());
        if (!scaleText) {
            EXPECT_LT(std::abs(cov), 0.05) << viewNames[v];
            // The goal (5 %) on the light except the spruce's, measured -5.2 / -5.4 / -4.0 %
            // (-4.2 / -4.2 / -3.3 % before the wood's blended edges): its wood, brighter than
            // its needles, is blended before all of the tree's needles, so the needles behind
            // it are drawn over it too (LodPass's draw order; docs/lod-accuracy.md).
            const double maxLight = std::string(proto.name) == "norway_spruce" ? 0.06 : 0.05;
            EXPECT_LT(std::abs(rad), maxLight) << viewNames[v];
        }
    }
}

INSTANTIATE_TEST_SUITE_P(Prototypes, LodTreeErrorGl, ::testing::ValuesIn(kLodPrototypes),
                         [](const ::testing::TestParamInfo<LodPrototype>& info) { return std::string(info.param.name); });

// The twig overlap table (render::twigOverlapTable, read as the shaders read it) against the
// exact union of the real twigs of both pines: their cone counts and the range of their
// spacings, over the views.
TEST(LodTreeErrorCpu, TwigOverlapTableOnTheRealTwigs) {
    struct Twig { const char* pine; double l, r; int n; double dh; int needles = 16; double angleDeg = 45; };
    // The species' twigs (docs/species.md): a Scots pine shoot of 3 years (~20 cones, dh
    // 1.1 cm, needles 5.5 cm at 40 deg, N 16), a Norway spruce one of 6 years (~48 cones,
    // dh 1 cm, needles 2 cm at 60 deg, N 16), and their shortest ones.
    const Twig twigs[] = {{"simple", 0.35, 0.0035, 40, 0.0105}, {"simple", 0.35, 0.0035, 40, 0.063},
                          {"simple", 0.35, 0.0035, 40, 0.084}, {"complex", 0.3, 0.003, 24, 0.02},
                          {"complex", 0.3, 0.003, 24, 0.049},
                          {"scots_pine", 0.055, 0.0009, 20, 0.011, 16, 40}, {"scots_pine", 0.055, 0.0009, 4, 0.011, 16, 40},
                          {"norway_spruce", 0.02, 0.0006, 48, 0.01, 16, 60},
                          {"norway_spruce", 0.02, 0.0006, 6, 0.01, 16, 60}};
    double worst = 0;
    for (const Twig& t : twigs) {
        forest::NeedleParams np;
        np.needlesPerCone = t.needles;
        np.needleLengthWorld = t.l;
        np.needleRadiusWorld = t.r;
        np.needleAngleRad = glm::radians(t.angleDeg);
        const render::TwigOverlapTable table = render::twigOverlapTable(np);
        for (double c : {-0.95, -0.7, -0.3, 0.0, 0.3, 0.7, 0.95}) {
            double exact = 0, sum = 0;
            for (double roll : {0.07, 0.31}) {
                exact += render::twigUnionArea(np, t.n, t.dh, c, roll, 256);
                sum += t.n * render::coneUnionArea(np, c, roll, 256);
            }
            const double fraction = render::twigUnionFraction(table, np, t.n, t.dh, c);
            const double err = fraction / (exact / sum) - 1;
            worst = std::max(worst, std::abs(err));
            std::printf("[lod-err] %s twig n %d dh %.4f (dh/l %.3f) cos(phi_V) %+.2f: union/sum exact %.3f, table %.3f "
                        "(%+.1f %%)\n", t.pine, t.n, t.dh, t.dh / t.l, c, exact / sum, fraction, 100 * err);
        }
    }
    std::printf("[lod-err] twig overlap table on the real twigs: worst %.1f %%\n", 100 * worst);
    // Measured 16.4 % (cos(phi_V) 0.95, dh/l 0.18: the view interpolation towards the exact
    // axis, where the cones' images coincide); 61.8 % before the rows below dh/l = 0.05 and the
    // far cone count.
    EXPECT_LT(worst, 0.20);
}

// Level 1's strip overlap table (render::stripOverlapTable): the strips' point-sampled
// composite against the exact union of the explicit needles. One needle alone: the strip's
// composite is its alpha times its area, i.e. the needle's projected area (seed Eq 5 with
// caps), which checks the sampler and the strip geometry against the union code. The
// prototypes' twigs: where a pixel holds many needle strips (needles of a few hundredths of a
// pixel, where test_lod measures level 1) independent layers over-cover by 10-15 %, as the
// whole trees did on the GL context; at level 1's switch width (0.4 px, render/lod.hpp) they
// are within 2 %; the table's scale brings the composite to the union, also between its
// widths.
TEST(LodTreeErrorCpu, StripOverlapTableMatchesTheExplicitNeedles) {
    forest::NeedleParams one;
    one.needlesPerCone = 1;
    one.needleLengthWorld = 0.3;
    one.needleRadiusWorld = 0.003;
    one.needleAngleRad = glm::radians(45.0);
    for (double w : {0.1, 0.4, 0.9}) {
        const render::StripOverlapSums s = render::stripOverlapSums(one, 1, 0.05, w, 1.0, 8, 2, 8);
        std::printf("[lod-err] one needle, width %.2f px: strip composite %.3f px, union %.3f px (%+.2f %%)\n", w,
                    s.compositePixels, s.unionPixels, 100 * (s.compositePixels / s.unionPixels - 1));
        EXPECT_NEAR(s.compositePixels / s.unionPixels, 1.0, 0.015) << "width " << w;
    }
    struct Twig { const char* name; double l, r, angleDeg; int n; double dh; };
    const Twig twigs[] = {{"simple_pine", 0.35, 0.0035, 45, 40, 0.063},
                          {"complex_pine", 0.3, 0.003, 45, 24, 0.049},
                          {"scots_pine", 0.055, 0.0009, 40, 20, 0.011},
                          {"norway_spruce", 0.025, 0.0006, 60, 48, 0.01}};
    for (const Twig& t : twigs) {
        forest::NeedleParams np;
        np.needlesPerCone = 16;
        np.needleLengthWorld = t.l;
        np.needleRadiusWorld = t.r;
        np.needleAngleRad = glm::radians(t.angleDeg);
        const render::StripOverlapTable table = render::stripOverlapTable(np, t.n, t.dh);
        for (double w : {0.02, 0.0324, 0.1, 0.4}) {
            const render::StripOverlapSums raw = render::stripOverlapSums(np, t.n, t.dh, w, 1.0);
            const double scale = render::stripOverlapScale(table, w);
            const render::StripOverlapSums fixed = render::stripOverlapSums(np, t.n, t.dh, w, scale);
            const double before = raw.compositePixels / raw.unionPixels - 1;
            std::printf("[lod-err] %s twig, needle %.3f px: independent strips %+.1f %% of the union, alpha scale "
                        "%.3f: %+.2f %%\n", t.name, w, 100 * before, scale,
                        100 * (fixed.compositePixels / fixed.unionPixels - 1));
            if (w < 0.04) {
                EXPECT_GT(before, 0.08) << t.name << " width " << w;
            }
            if (w > 0.3) {
                EXPECT_LT(std::abs(before), 0.02) << t.name << " width " << w;
            }
            EXPECT_NEAR(fixed.compositePixels / fixed.unionPixels, 1.0, 0.01) << t.name << " width " << w;
        }
    }
}

// glsl/lod/lod_overlap.glsl reads the strip overlap table with the sizes render/lod.hpp
// computes it with (its #defines against the C++ constants).
TEST(LodTreeErrorCpu, StripOverlapTableSizesAgreeWithTheShader) {
    std::ifstream in(CONIFER_TEST_SCENES "/../../glsl/lod/lod_overlap.glsl");
    ASSERT_TRUE(in) << "glsl/lod/lod_overlap.glsl";
    std::string line;
    int widths = -1;
    double width0 = -1;
    while (std::getline(in, line)) {
        std::sscanf(line.c_str(), "#define STRIP_OVERLAP_WIDTHS %d", &widths);
        std::sscanf(line.c_str(), "#define STRIP_OVERLAP_WIDTH0 %lf", &width0);
    }
    EXPECT_EQ(widths, render::kStripOverlapWidths);
    EXPECT_DOUBLE_EQ(width0, render::kStripOverlapWidth0);
}

// The crown overlap table (render/crown_overlap.hpp) of the four prototypes: the crown's
// layered composite (level 2's sprites, level 3's strips) at the table's scale against the
// crown's union resolved below the pixel, on views it was not fitted on (azimuths 0, 90 and
// 200 degrees, elevations 0, 35 and -20 degrees; the table is fitted at 10 + 137.5 k degrees of
// azimuth and elevations -90 + 15 i) and at the footprints tests/lod uses.
// The crown overlap table as NeedleTableCache computes it, on 9 views it was not fitted on,
// against the dense brute-force sums (render::crownOverlapSums' defaults: union points R / 4
// apart, 4x4 samples per pixel), at test_lod_tree_error's footprints times pixelScale.
void checkCrownOverlapOnUnfittedViews(const char* name, const forest::TreeModel& tree, double pixelScale) {
    render::CrownOverlapInputs in;
    in.tree = &tree;
    const forest::NeedleParams& np = in.tree->cone.params;
    in.coneUnion = render::coneUnionTable(np, 512, 4);
    in.twigOverlap = render::twigOverlapTable(np, 128, 2);
    // The table as NeedleTableCache computes it; the sums below that check it are the dense
    // brute force (render::crownOverlapSums' defaults: union cells of R / 4, 4x4 per pixel).
    const auto start = std::chrono::steady_clock::now();
    const render::CrownOverlapTable table = render::crownOverlapTable(in, render::crownOverlapSamplingFor(*in.tree));
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    const double R = in.tree->cone.rimRadiusWorld;
    std::printf("[crown] %s: %zu twigs, table %.0f ms\n", name, in.tree->twigs.size(), ms);
    if (std::getenv("CONIFER_CROWN_DENSE")) { // the dense table beside it: time and largest difference
        const auto t0 = std::chrono::steady_clock::now();
        const render::CrownOverlapTable dense = render::crownOverlapTable(in, render::CrownOverlapSampling{});
        const double denseMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
        double worst[2] = {0, 0};
        for (std::size_t k = 0; k < dense.cones.size(); ++k) {
            worst[0] = std::max(worst[0], std::abs(double(table.cones[k]) / dense.cones[k] - 1));
            worst[1] = std::max(worst[1], std::abs(double(table.twigs[k]) / dense.twigs[k] - 1));
        }
        std::printf("[crown] %s: dense table %.0f ms (%.1fx); largest entry difference level 2 %.2f %%, level 3 %.2f %%\n",
                    name, denseMs, denseMs / ms, 100 * worst[0], 100 * worst[1]);
    }
    for (int level = 2; level <= 3; ++level) {
        const render::CrownOverlapLevel& t = level == 2 ? table.cones : table.twigs;
        const double pixel = (level == 2 ? 0.575 : 1.725) * pixelScale;
        // Per elevation: the footprints of azimuth cell 0, then the azimuth cells at the test's
        // footprint (the nearest entry).
        const int jTest = std::clamp(
            static_cast<int>(std::lround(std::log2(pixel / R / render::kCrownOverlapFootprint0))),
            0, render::kCrownOverlapFootprints - 1);
        for (int i = 0; i < render::kCrownOverlapViews; ++i) {
            std::printf("[crown] %s level %d elevation %+5.1f:", name, level,
                        glm::degrees(render::crownOverlapElevation(i)));
            for (int j = 0; j < render::kCrownOverlapFootprints; ++j)
                std::printf(" %.3f",
                            t[static_cast<std::size_t>(i * render::kCrownOverlapAzimuthCells *
                                                           render::kCrownOverlapFootprints +
                                                       j)]);
            std::printf("; azimuths at footprint %d:", jTest);
            for (int a = 0; a < render::kCrownOverlapAzimuthCells; ++a)
                std::printf(" %.3f",
                            t[static_cast<std::size_t>((i * render::kCrownOverlapAzimuthCells + a) *
                                                           render::kCrownOverlapFootprints +
                                                       jTest)]);
            std::printf("\n");
        }
        double sumAbs = 0, sumAbsBlind = 0;
        int views = 0;
        for (double elevation : {0.0, 35.0, -20.0}) {
            for (double azimuth : {0.0, 55.0, 90.0, 145.0, 200.0, 290.0}) {
                const glm::dvec3 d(std::cos(glm::radians(elevation)) * std::cos(glm::radians(azimuth)),
                                   std::sin(glm::radians(elevation)),
                                   std::cos(glm::radians(elevation)) * std::sin(glm::radians(azimuth)));
                const double scale = render::crownOverlapScale(t, d, pixel / R);
                // The table's azimuth cells averaged (what an azimuth-blind table would read).
                double averaged = 0;
                for (int a = 0; a < render::kCrownOverlapAzimuthCells; ++a)
                    averaged +=
                        render::crownOverlapScale(
                            t,
                            render::crownOverlapDirection(glm::radians(elevation),
                                                          2.0 * glm::pi<double>() * a /
                                                              render::kCrownOverlapAzimuthCells),
                            pixel / R) /
                        render::kCrownOverlapAzimuthCells;
                const render::CrownOverlapSums before = render::crownOverlapSums(in, level, d, pixel, 1.0);
                const render::CrownOverlapSums after = render::crownOverlapSums(in, level, d, pixel, scale);
                const render::CrownOverlapSums blind =
                    render::crownOverlapSums(in, level, d, pixel, averaged);
                const double err = after.layeredArea / after.unionArea - 1;
                const double errBlind = blind.layeredArea / blind.unionArea - 1;
                std::printf("[crown] %s level %d elevation %+3.0f azimuth %3.0f: layered/union "
                            "%+.1f %% -> %+.1f %% "
                            "(scale %.3f; azimuth cells averaged %.3f: %+.1f %%)\n",
                            name, level, elevation, azimuth,
                            100 * (before.layeredArea / before.unionArea - 1), 100 * err, scale,
                            averaged, 100 * errBlind);
                sumAbs += std::abs(err);
                sumAbsBlind += std::abs(errBlind);
                ++views;
                // Measured worst -7.9 % (complex pine, level 2, horizontal: its whorls' 16
                // branches make the edge-on overlap vary with the azimuth, a ripple the azimuth
                // cells leave out; level 2 has none) and +6.9 % (Scots pine, level 3, -20 degrees,
                // azimuth 290; +9.5 % with the cells averaged, +8.9 % at 35 degrees, azimuth 90
                // before the cells, now +3.3 %); +35 % before the table.
                EXPECT_LT(std::abs(err), 0.085) << name << " level " << level << " elevation "
                                                << elevation << " azimuth " << azimuth;
            }
        }
        std::printf("[crown] %s level %d: mean |layered/union - 1| %.2f %% (azimuth cells averaged "
                    "%.2f %%)\n",
                    name, level, 100 * sumAbs / views, 100 * sumAbsBlind / views);
        // Mean over the views: measured <= 3.8 % (complex pine, level 2).
        EXPECT_LT(sumAbs / views, 0.05) << name << " level " << level;
        // Level 3's azimuth cells, on azimuths none of their fits sampled, do better than their
        // average (the Scots pine 2.1 against 2.6 %, the complex pine 1.4 against 1.7 %; the
        // default forest's coarse tables have none: on their round crowns the factor gave 0.68
        // against 0.70 %, for twice the table's time).
        if (level == 3) {
            EXPECT_LT(sumAbs / views, sumAbsBlind / views + 0.0025) << name;
        }
    }
}

TEST(LodTreeErrorCpu, CrownOverlapTableOnUnfittedViews) {
    for (const LodPrototype& proto : kLodPrototypes) {
        const scene::Scene s = scene::parseScene(prototypeScene(proto), "tree_error.json", CONIFER_TEST_SCENES "/../grammars");
        const world::World w = world::buildWorld(s);
        checkCrownOverlapOnUnfittedViews(proto.name, w.prototypes[0].model, proto.pixelScale);
    }
}

// The coarse sampling (kCrownOverlapTableSampling, trees of kCrownOverlapCoarseTwigs twigs and
// more) on the default forest's first Scots pine and Norway spruce (4 214 and 6 529 twigs).
TEST(LodTreeErrorCpu, CoarseCrownOverlapTableOnUnfittedViews) {
    std::ifstream file(CONIFER_TEST_SCENES "/default.json");
    ASSERT_TRUE(file) << "assets/scenes/default.json";
    const std::string text((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
    const scene::Scene s = scene::parseScene(text, "default.json", CONIFER_TEST_SCENES "/../grammars");
    const world::World w = world::buildWorld(s);
    const double simpleR = 0.35 * std::sin(glm::radians(45.0)); // LodPrototype::pixelScale's unit
    for (const char* name : {"scots_pine_0", "norway_spruce_0"}) {
        const auto p = std::find_if(w.prototypes.begin(), w.prototypes.end(),
                                    [&](const world::Prototype& q) { return q.name == name; });
        ASSERT_NE(p, w.prototypes.end()) << name;
        ASSERT_GE(p->model.twigs.size(), render::kCrownOverlapCoarseTwigs) << name;
        checkCrownOverlapOnUnfittedViews(name, p->model, p->model.cone.rimRadiusWorld / simpleR);
    }
}

// glsl/lod/crown_overlap.glsl reads the table with the sizes the C++ computes it with.
TEST(LodTreeErrorCpu, CrownOverlapTableSizesAgreeWithTheShader) {
    std::ifstream in(CONIFER_TEST_SCENES "/../../glsl/lod/crown_overlap.glsl");
    ASSERT_TRUE(in) << "glsl/lod/crown_overlap.glsl";
    std::string line;
    int views = -1, azimuths = -1, footprints = -1;
    double footprint0 = -1;
    while (std::getline(in, line)) {
        std::sscanf(line.c_str(), "#define CROWN_OVERLAP_VIEWS %d", &views);
        std::sscanf(line.c_str(), "#define CROWN_OVERLAP_AZIMUTHS %d", &azimuths);
        std::sscanf(line.c_str(), "#define CROWN_OVERLAP_FOOTPRINTS %d", &footprints);
        std::sscanf(line.c_str(), "#define CROWN_OVERLAP_FOOTPRINT0 %lf", &footprint0);
    }
    EXPECT_EQ(views, render::kCrownOverlapViews);
    EXPECT_EQ(azimuths, render::kCrownOverlapAzimuthCells);
    EXPECT_EQ(footprints, render::kCrownOverlapFootprints);
    EXPECT_DOUBLE_EQ(footprint0, render::kCrownOverlapFootprint0);
}
