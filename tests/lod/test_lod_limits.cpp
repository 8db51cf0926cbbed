// Where lim1 belongs: the error of level 1 (needle strips) and level 2 (needle cones, resolved
// at these sizes) against the explicit-needle reference, and what each costs in fragments, at
// a range of pixel footprints (needle width in pixels); then the default limits' choice at each
// footprint against those measurements: level 1 is never chosen where level 2 is within the
// error target, and where level 1 is chosen it is the more accurate. The figures are printed
// ("[lod-limits] ...") and copied into docs/lod.md, "Default limits".
#include "gl/shader_library.hpp"
#include "image/image_file.hpp"
#include "render/frame_renderer.hpp"
#include "render/lod.hpp"
#include "render/offscreen.hpp"
#include "scene/scene.hpp"
#include "world/world.hpp"

#include "lod_test_scene.hpp"
#include "support/gl_suite.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

using namespace conifer;

namespace {

constexpr float kTreeHeight = 12.0f;  // the simple pine's wood height
constexpr float kDistance = 30.0f;    // eye to the tree's axis; the field of view sets the footprint
constexpr int kSize = 48;             // image side, pixels
constexpr int kReferenceSpp = 8;      // level 0's samples per pixel for the reference
constexpr double kNeedleWidthWorld = 2 * 0.0035; // the pine's needles (lodPineNeedles)

// The error target of auto: a level is good enough where its tree error (below) is at most this
// much. 0.25 is level 2's error where the seed uses it (cones about a pixel: tests/lod/test_lod,
// PSNR 27 dB on a 24x24 tree, relative error 0.2-0.3 here), and below level 0's own error when
// drawn at the frame's one sample per pixel once needles are under a pixel (printed below).
constexpr double kErrorTarget = 0.25;

double luma(const float* p) { return 0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2]; }

// The tree's error in an image: ||img - ref|| / ||ref - background|| over all pixels and RGB
// channels, i.e. the RMS error relative to the RMS of the tree's own contribution to the
// reference (0: the reference; 1: as wrong as leaving the tree out), and the tree's integrated
// luma relative to the reference's (the coverage-and-light balance).
struct TreeError {
    double relative = 0;
    double signal = 0;
};
TreeError treeError(const image::LinearImage& img, const image::LinearImage& ref, const image::LinearImage& bg) {
    double num = 0, den = 0, sImg = 0, sRef = 0;
    for (int y = 0; y < img.height; ++y)
        for (int x = 0; x < img.width; ++x) {
            const float *a = img.pixel(x, y), *r = ref.pixel(x, y), *b = bg.pixel(x, y);
            for (int c = 0; c < 3; ++c) {
                num += (a[c] - r[c]) * (a[c] - r[c]);
                den += (r[c] - b[c]) * (r[c] - b[c]);
            }
            sImg += luma(a) - luma(b);
            sRef += luma(r) - luma(b);
        }
    return {std::sqrt(num / std::max(den, 1e-30)), sImg / sRef - 1.0};
}

class LodLimits : public conifer::testing::GlSuite {
protected:
    static scene::Scene pine(const std::string& trees) {
        return scene::parseScene(lodPineScene(trees), "lod_limits.json", CONIFER_TEST_SCENES "/../grammars");
    }
    // Seen horizontally from kDistance, aimed `aimX` metres beside the axis at `aimY` metres up,
    // the vertical field of view such that a needle at the axis is `needlePixels` wide.
    static render::CameraView view(double needlePixels, float aimX, float aimY, float* pixelAngle) {
        *pixelAngle = static_cast<float>(kNeedleWidthWorld / (needlePixels * kDistance));
        const float fov = 2.0f * std::atan(0.5f * kSize * *pixelAngle);
        return {{aimX, aimY, kDistance}, {aimX, aimY, 0}, glm::degrees(fov), 0.5f, 20000};
    }
    image::LinearImage renderLevel(const scene::Scene& s, const std::string& level, const render::CameraView& cam,
                                   int spp, render::FrameStats* stats = nullptr) {
        render::FrameRenderer r(*shaders_, s);
        scene::LodSettings lod = s.lod;
        lod.level = level;
        r.setLod(lod);
        render::Supersampler ss(*shaders_);
        image::LinearImage img = ss.render(r, cam, kSize, kSize, spp);
        if (stats) *stats = r.stats();
        return img;
    }
};

} // namespace

// Level 1 vs level 2 vs the reference from needles 3 px wide (cones 212 px) to 0.1 px (cones
// 7 px; level 2 draws them resolved throughout), and the default limits' choice at each.
// Measured (docs/lod.md): level 1 is the more accurate at every footprint (0.14-0.30 against
// 0.19-0.43); level 1's fragments grow as 1/width (its strips are widened to a pixel: 6.8 per
// pixel at 3 px, 28 at 0.5 px, 127 at 0.1 px) while level 2's stay at 21-43; level 2 comes
// within the target below about half a pixel, where it also becomes the cheaper.
TEST_F(LodLimits, LevelOneOnlyWhereLevelTwoMissesTheTarget) {
    const scene::Scene s = pine(R"({ "prototype": "simple_pine", "position": [0, 0], "rotation": 20 })");
    const scene::Scene empty = pine("");
    const world::World w = world::buildWorld(s);
    const forest::TreeModel& model = w.prototypes[0].model;
    // Three aims into the crown (beside the trunk, low, high), summed: a small patch may hold
    // few needles; together they sample the crown's density.
    const struct { float x, y; } aims[] = {{1.1f, 6.0f}, {-0.6f, 4.2f}, {0.4f, 8.3f}};
    const double footprints[] = {3.0, 1.0, 0.7, 0.5, 0.25, 0.1};
    int checked = 0;
    for (double needlePx : footprints) {
        double e0 = 0, e1 = 0, e2 = 0, s1 = 0, s2 = 0, f0 = 0, f1 = 0, f2 = 0;
        float pixelAngle = 0;
        for (const auto& aim : aims) {
            const render::CameraView cam = view(needlePx, aim.x, aim.y, &pixelAngle);
            const image::LinearImage ref = renderLevel(s, "0", cam, kReferenceSpp);
            const image::LinearImage bg = renderLevel(empty, "0", cam, kReferenceSpp);
            render::FrameStats st0, st1, st2;
            // The candidates at the viewer's and `render`'s default one sample per pixel.
            const image::LinearImage l0 = renderLevel(s, "0", cam, 1, &st0);
            const image::LinearImage l1 = renderLevel(s, "1", cam, 1, &st1);
            const image::LinearImage l2 = renderLevel(s, "2", cam, 1, &st2);
            const TreeError a0 = treeError(l0, ref, bg), a1 = treeError(l1, ref, bg), a2 = treeError(l2, ref, bg);
            e0 += a0.relative / 3;
            e1 += a1.relative / 3;
            e2 += a2.relative / 3;
            s1 += a1.signal / 3;
            s2 += a2.signal / 3;
            f0 += static_cast<double>(st0.fragmentsShaded) / (3.0 * kSize * kSize);
            f1 += static_cast<double>(st1.fragmentsShaded) / (3.0 * kSize * kSize);
            f2 += static_cast<double>(st2.fragmentsShaded) / (3.0 * kSize * kSize);
            EXPECT_EQ(st2.conesResolved > 0, true) << "level 2 draws these cones resolved";
        }
        const double distance = kNeedleWidthWorld / (needlePx * pixelAngle);
        const render::LodLimits lim = render::defaultLodLimits(model, pixelAngle);
        const int chosen = render::chooseLevel(distance, lim, 0).nearLevel;
        std::printf("[lod-limits] needle %.2f px (cone %.0f px): error level 0 @1spp %.3f, level 1 %.3f (signal "
                    "%+.1f %%), level 2 %.3f (signal %+.1f %%); fragments per pixel %.2f / %.2f / %.2f; "
                    "lim1 %.1f m at d %.1f m: auto draws level %d\n",
                    needlePx, needlePx * 2 * model.cone.rimRadiusWorld / kNeedleWidthWorld, e0, e1, 100 * s1, e2,
                    100 * s2, f0, f1, f2, lim.lim1World, distance, chosen);
        // The issue's rule: never level 1 where level 2 is within the target; level 1 only
        // where it is the more accurate; and not level 2 where level 1 is within the target
        // (or better than level 2) and costs fewer fragments.
        if (e2 <= kErrorTarget) {
            EXPECT_NE(chosen, 1) << "needle " << needlePx << " px: level 2 is within the target (" << e2 << ")";
        }
        if (chosen == 1) {
            EXPECT_LT(e1, e2) << "needle " << needlePx << " px: level 1 chosen but less accurate than level 2";
        }
        if (chosen == 2 && (e1 <= kErrorTarget || e2 > kErrorTarget) && e1 < e2) {
            EXPECT_GT(f1, f2) << "needle " << needlePx << " px: level 2 chosen where level 1 is more accurate "
                              << "and cheaper";
        }
        ++checked;
    }
    EXPECT_EQ(checked, 6);
}

// Where lim3 belongs (issue 17, the measures of issue 14): level 4 (one ray-marched proxy per
// tree) against the levels it replaces, at whole-tree sizes of 24, 48, 96 and 192 px across
// the tree's largest extent, two views each (side, 35 degrees above), the tree alone in a black
// sky. The simple pine against the explicit-needle reference (8 spp); the Scots pine of the
// forest stand against level 3 at 8 spp (its 544 368 needles make a level-0 reference take
// minutes). Error: treeError's relative RMS error at 1 spp (what view and render draw); cost:
// fragments shaded per tree pixel (the tree's size squared) and the proxies the vertex stage runs.
// The rule (render/lod.hpp): level 4 is good enough at a size where its error is at most
// kLevel4ErrorMargin above the better of levels 2 and 3 (at 1 spp these alias: level 3 against
// itself at 8 spp is 0.22-0.26). Asserted, with the default limits: where level 4 is chosen
// the rule holds and it shades fewer fragments than the level it replaces (2 or 3, by lim2);
// on both pines it is chosen at every size up to kLevel4TreePixels where it is good and
// cheaper there and at every smaller size (the seed's simple pine, whose lim2 is kilometres
// away, is drawn at level 4, not 2, there); for the Scots pine, the strictest, wherever the
// rule holds at that size and every smaller one (what sets kLevel4TreePixels). The figures are
// printed ("[lod-limits] ...") and copied into docs/lod.md, "Where lim3 belongs".
namespace {

struct SizeMeasure {
    double errorL2 = 0, errorL3 = 0, errorL4 = 0, error4vs3 = 0, signal4 = 0, signal4vs3 = 0;
    double fragmentsL2 = 0, fragmentsL3 = 0, fragmentsL4 = 0; // per tree pixel (the tree's box)
    double proxiesL2 = 0, proxiesL3 = 0;
};

} // namespace

class LodLimitsTree : public conifer::testing::GlSuite {
protected:
    // The scene with `prototype` in place of the simple pine (empty: the simple pine), a black
    // sky (so an image is the tree's own premultiplied light, as in tests/lod/test_lod_tree).
    static scene::Scene withPrototype(const std::string& prototype) {
        std::string text = lodPineScene(R"({ "prototype": "simple_pine", "position": [0, 0], "rotation": 20 })");
        const std::size_t a = text.find("\"prototypes\": [") + 15, b = text.find("\"forest\"");
        if (!prototype.empty()) text = text.substr(0, a) + " " + prototype + " ], " + text.substr(b);
        scene::Scene s = scene::parseScene(text, "lod_limits_tree.json", CONIFER_TEST_SCENES "/../grammars");
        s.lights.skyZenith = s.lights.skyHorizon = glm::vec3(0);
        return s;
    }
    image::LinearImage frame(render::FrameRenderer& r, const scene::Scene& s, const std::string& level,
                             const render::CameraView& cam, int size, int spp, render::FrameStats* stats = nullptr) {
        scene::LodSettings lod = s.lod;
        lod.level = level;
        r.setLod(lod);
        render::Supersampler ss(*shaders_);
        image::LinearImage img = ss.render(r, cam, size, size, spp);
        if (stats) *stats = r.stats();
        return img;
    }
    static constexpr float kLift = 500.0f; // the tree floats in the sky; near and far clip the ground
    static constexpr float kD = 400.0f;    // eye distance
    // The tree `sizePx` pixels across its largest extent, seen from direction `dirToEye` (the
    // image 1.25 sizePx + 8 px square).
    static render::CameraView view(const forest::TreeModel& m, double sizePx, glm::vec3 dirToEye, int* size,
                                   float* pixelAngle) {
        const glm::dvec3 e = m.bounds.max - m.bounds.min;
        const double extent = std::max({e.x, e.y, e.z});
        *pixelAngle = static_cast<float>(extent / (sizePx * kD));
        *size = static_cast<int>(1.25 * sizePx) + 8;
        const float fov = 2.0f * std::atan(0.5f * *size * *pixelAngle);
        const glm::vec3 target = glm::vec3(0.5 * (m.bounds.min + m.bounds.max)) + glm::vec3(0, kLift, 0);
        return {target + kD * glm::normalize(dirToEye), target, glm::degrees(fov), 0.5f * kD, 2.0f * kD};
    }
    SizeMeasure measure(const scene::Scene& s, double sizePx, bool withLevel0) {
        world::World w = world::buildWorld(s);
        const forest::TreeModel m = w.prototypes[0].model;
        w.instances[0].position.y += kLift;
        render::FrameRenderer r(*shaders_, s, std::move(w));
        const glm::vec3 views[] = {{0, 0.02f, 1}, {0, 0.7f, 1}};
        SizeMeasure out;
        for (const glm::vec3& dir : views) {
            int size = 0;
            float pixelAngle = 0;
            const render::CameraView cam = view(m, sizePx, dir, &size, &pixelAngle);
            frame(r, s, "auto", cam, size, 1); // level 4's tables are built only for auto or 4
            image::LinearImage bg; // the black sky
            bg.width = bg.height = size;
            bg.rgba.assign(static_cast<std::size_t>(size) * size * 4, 0.0f);
            render::FrameStats st2, st3, st4;
            const image::LinearImage l2 = frame(r, s, "2", cam, size, 1, &st2);
            const image::LinearImage l3 = frame(r, s, "3", cam, size, 1, &st3);
            const image::LinearImage l4 = frame(r, s, "4", cam, size, 1, &st4);
            const image::LinearImage l3ref = frame(r, s, "3", cam, size, kReferenceSpp);
            const image::LinearImage ref = withLevel0 ? frame(r, s, "0", cam, size, kReferenceSpp) : l3ref;
            const TreeError a2 = treeError(l2, ref, bg), a3 = treeError(l3, ref, bg), a4 = treeError(l4, ref, bg);
            const TreeError a43 = treeError(l4, l3ref, bg);
            const double n = static_cast<double>(std::size(views));
            out.errorL2 += a2.relative / n;
            out.errorL3 += a3.relative / n;
            out.errorL4 += a4.relative / n;
            out.signal4 += a4.signal / n;
            out.error4vs3 += a43.relative / n;
            out.signal4vs3 += a43.signal / n;
            // Per pixel of the tree's size squared: what each level shades for this tree.
            const double px = sizePx * sizePx * n;
            out.fragmentsL2 += static_cast<double>(st2.fragmentsShaded) / px;
            out.fragmentsL3 += static_cast<double>(st3.fragmentsShaded) / px;
            out.fragmentsL4 += static_cast<double>(st4.fragmentsShaded) / px;
            out.proxiesL2 += static_cast<double>(st2.proxiesDrawn) / n;
            out.proxiesL3 += static_cast<double>(st3.proxiesDrawn) / n;
        }
        return out;
    }
    void check(const std::string& name, const scene::Scene& s, bool withLevel0, bool setsTheLimit) {
        const world::World w = world::buildWorld(s);
        const forest::TreeModel& m = w.prototypes[0].model;
        const double sizes[] = {24, 48, 96, 192};
        bool goodFromBelow = true;          // the rule holds at this size and every smaller one
        bool goodAndCheaperFromBelow = true; // and level 4 is the cheaper there too
        int level4Sizes = 0;
        for (double sizePx : sizes) {
            const SizeMeasure e = measure(s, sizePx, withLevel0);
            int size = 0;
            float pixelAngle = 0;
            (void)view(m, sizePx, {0, 0.02f, 1}, &size, &pixelAngle);
            const render::LodLimits lim = render::resolveLodLimits(s.lod, m, pixelAngle);
            const glm::dvec3 ext = m.bounds.max - m.bounds.min;
            // Just beyond the distance where the tree is sizePx across (at exactly lim3 the choice
            // would rest on rounding).
            const double distance = 1.001 * std::max({ext.x, ext.y, ext.z}) / (sizePx * pixelAngle);
            const int chosen = render::chooseLevel(distance, lim, 0).nearLevel;
            const double best = std::min(e.errorL2, e.errorL3);
            const bool good = e.errorL4 <= best + render::kLevel4ErrorMargin;
            // Without level 4 auto would draw level 2 before lim2, level 3 beyond.
            const int replaced = distance < lim.lim2World ? 2 : 3;
            const double replacedFragments = replaced == 2 ? e.fragmentsL2 : e.fragmentsL3;
            const bool cheaper = e.fragmentsL4 < replacedFragments;
            std::printf("[lod-limits] %s %.0f px: error vs %s: level 2 %.3f, level 3 %.3f, level 4 %.3f (signal %+.1f %%); "
                        "level 4 vs 3 %.3f (signal %+.1f %%); fragments per tree pixel %.2f / %.2f / %.2f; proxies "
                        "level 2 %.0f, level 3 %.0f, level 4 1; lim2 %.0f m, lim3 %.0f m at d %.0f m: auto draws level %d\n",
                        name.c_str(), sizePx, withLevel0 ? "level 0" : "level 3 at 8 spp", e.errorL2, e.errorL3,
                        e.errorL4, 100 * e.signal4, e.error4vs3, 100 * e.signal4vs3, e.fragmentsL2, e.fragmentsL3,
                        e.fragmentsL4, e.proxiesL2, e.proxiesL3, lim.lim2World, lim.lim3World, distance, chosen);
            if (chosen == 4) {
                ++level4Sizes;
                EXPECT_TRUE(good) << name << " at " << sizePx << " px: level 4 chosen with error " << e.errorL4
                                  << ", more than " << render::kLevel4ErrorMargin << " above levels 2-3's " << best;
                EXPECT_TRUE(cheaper) << name << " at " << sizePx << " px: level 4 chosen with " << e.fragmentsL4
                                     << " fragments per tree pixel, level " << replaced << " shades "
                                     << replacedFragments;
            }
            goodFromBelow = goodFromBelow && good;
            goodAndCheaperFromBelow = goodAndCheaperFromBelow && good && cheaper;
            if (goodAndCheaperFromBelow && sizePx <= render::kLevel4TreePixels) {
                EXPECT_EQ(chosen, 4) << name << " at " << sizePx << " px: level 4 is within the target and cheaper "
                                     << "than level " << replaced << " here and at every smaller size, yet level "
                                     << chosen << " is drawn";
            }
            if (setsTheLimit && goodFromBelow) {
                EXPECT_EQ(chosen, 4) << name << " at " << sizePx << " px: level 4 is good enough here and at every "
                                     << "smaller size, yet not chosen";
            }
        }
        EXPECT_GT(level4Sizes, 0) << name << ": level 4 never chosen";
    }
};

TEST_F(LodLimitsTree, SeedPineAtLevelFourNotTwoWhereWithinTheTargetAndCheaper) {
    // The paper's pines carry cones along whole branches: lim2 is kilometres away, so without
    // lim3 below lim2 the tree was 1 321 cone sprites at every size here (level 2).
    check("simple pine", withPrototype(""), true, false);
}

TEST_F(LodLimitsTree, LevelFourWhereItIsWithinTheTargetOfLevelThreeScotsPine) {
    const std::string pine = R"({ "name": "simple_pine", "grammar": "scots_pine.lsys", "seed": 101,
          "needles": { "per_cone": 16, "length": 0.055, "radius": 0.0009, "angle": 40, "cone_spacing": 0.011 },
          "needle_material": { "diffuse": [0.07, 0.15, 0.07], "specular": [0.05, 0.06, 0.05], "shininess": 20 },
          "bark_material": { "diffuse": [0.36, 0.2, 0.11], "specular": [0.02, 0.02, 0.02], "shininess": 8 } })";
    check("Scots pine", withPrototype(pine), false, true);
}
