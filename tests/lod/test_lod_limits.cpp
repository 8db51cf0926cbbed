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
