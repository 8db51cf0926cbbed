// Levels 1-3 against level 0 on isolated elements: one needle, one needle cone, one twig,
// each alone in the sky, seen at the distance where the level is used. Coverage and
// radiance are measured separately: every view is rendered twice, over a black and over a
// white background (the sky gradient set to 0 and to 1; the sky's ambient light unchanged),
// so that with premultiplied output C + (1 - alpha) B per pixel
//   alpha = 1 - (I_white - I_black),   premultiplied radiance = I_black.
// Summed over the image, alpha is the element's projected area in pixels and I_black its
// radiance times area: level 1 is exact by construction (seed Eq 1, 3, 5), the cone and
// twig levels must reproduce it. The figures are printed ("[lod-iso] ...") and copied into
// docs/lod.md and docs/accuracy.md.
#include "core/error.hpp"
#include "forest/needle_cone.hpp"
#include "forest/twig.hpp"
#include "gl/shader_library.hpp"
#include "platform/gl_context.hpp"
#include "render/frame_renderer.hpp"
#include "render/offscreen.hpp"
#include "scene/scene.hpp"
#include "world/world.hpp"

#include "lod_isolated.hpp"
#include "lod_test_scene.hpp"
#include "support/gl_suite.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <string>
#include <cstdio>
#include <glm/geometric.hpp>
#include <glm/trigonometric.hpp>

using namespace conifer;

namespace {

using lodtest::isolatedTwig;
using lodtest::Measure;

constexpr int kReferenceScale = 128;

class LodIsolatedGl : public conifer::testing::GlSuite {
protected:
    // Element `model` at `level`, seen from direction `dirToEye` at distance d, with the
    // pixel footprint `pixelWorld` at that distance, on a size x size image. Level 0 is
    // resolution-independent: rendered kReferenceScale times finer, one sample per fine pixel
    // (a needle 0.07 px wide becomes 9 px wide). Supersampling it instead leaves ~40 sample
    // hits on a lone needle at 256 spp: +-10 % noise (measured), more than the errors sought.
    Measure measure(const forest::TreeModel& model, int level, glm::dvec3 dirToEye, double d, double pixelWorld,
                    int size, int spp, const std::function<void(scene::Scene&)>& edit = {}) {
        const int scale = level == 0 ? kReferenceScale : 1;
        return lodtest::measureIsolated(*shaders_, model, level, dirToEye, d, pixelWorld, size, level == 0 ? 1 : spp,
                                        scale, nullptr, edit);
    }
};

using lodtest::kDirToEye;
using lodtest::kViews;
using lodtest::View;

void report(const char* what, const char* view, const Measure& ref, const Measure& m, double& worstCov,
            double& worstRad) {
    const double cov = m.coverage / ref.coverage - 1, rad = m.meanRadiance() / ref.meanRadiance() - 1;
    const double sig = m.radiance / ref.radiance - 1;
    std::printf("[lod-iso] %-26s %-9s coverage %+6.1f %%, mean radiance %+6.1f %%, premultiplied %+6.1f %% "
                "(ref %.3f px, radiance %.4f vs %.4f)\n", what, view, 100 * cov, 100 * rad, 100 * sig, ref.coverage,
                m.meanRadiance(), ref.meanRadiance());
    worstCov = std::max(worstCov, std::abs(cov));
    worstRad = std::max(worstRad, std::abs(rad));
}

} // namespace

// One needle, level 1 against level 0, at the distance where level 1 is used (its cone
// 2.3 px wide: pixel footprint 0.107 m for l = 0.35 m, phi = 45 deg).
TEST_F(LodIsolatedGl, OneNeedleLevel1MatchesExplicit) {
    double worstCov = 0, worstRad = 0;
    for (const View& v : kViews) {
        const forest::TreeModel m = isolatedTwig(1, 1, v.axis);
        const Measure ref = measure(m, 0, kDirToEye, 60, 0.107, 12, 256);
        const Measure l1 = measure(m, 1, kDirToEye, 60, 0.107, 12, 64);
        report("needle, level 1 vs 0", v.name, ref, l1, worstCov, worstRad);
        double area = 0;
        for (const forest::Needle& n : forest::twigNeedles(m.cone, m.twigs[0])) {
            const double sv = glm::length(glm::cross(n.direction, kDirToEye));
            area += 2 * n.radiusWorld * n.lengthWorld * sv + M_PI * n.radiusWorld * n.radiusWorld * std::abs(glm::dot(n.direction, kDirToEye));
        }
        std::printf("[lod-iso]   analytic cylinder area %.3f px\n", area / (0.107 * 0.107));
    }
    std::printf("[lod-iso] needle level 1: worst coverage %.1f %%, worst mean radiance %.1f %%\n", 100 * worstCov,
                100 * worstRad);
    // Level 0's needle is an 8-sided prism: its projected width is 0.947 .. 1.026 of 2r with
    // the roll (mean 1: render::unitCylinder; level 1 models the true cylinder), and its
    // smooth-normal facets shade a needle lit from behind differently from a cylinder;
    // measured worst 4.0 % / 7.3 % (6.7 % / 6.3 % with the prism's corners on the circle).
    EXPECT_LT(worstCov, 0.09);
    EXPECT_LT(worstRad, 0.09);
}

// The needle's radiance term by term (sky only, sun diffuse only, sun specular only), so a
// radiance error is traced to its term.
TEST_F(LodIsolatedGl, OneNeedleLevel1LightTerms) {
    const auto skyOnly = [](scene::Scene& s) { s.lights.suns.clear(); };
    const auto sunDiffuse = [](scene::Scene& s) {
        s.lights.skyIntensity = 0;
        s.prototypes[0].needle.specular = glm::vec3(0);
    };
    const auto sunSpecular = [](scene::Scene& s) {
        s.lights.skyIntensity = 0;
        s.prototypes[0].needle.diffuse = glm::vec3(0);
    };
    const struct { const char* name; std::function<void(scene::Scene&)> edit; } terms[] = {
        {"sky only", skyOnly}, {"sun diffuse", sunDiffuse}, {"sun specular", sunSpecular}};
    double worst[3] = {0, 0, 0};
    for (const View& v : kViews) {
        const forest::TreeModel m = isolatedTwig(1, 1, v.axis);
        for (int t = 0; t < 3; ++t) {
            const Measure ref = measure(m, 0, kDirToEye, 60, 0.107, 12, 256, terms[t].edit);
            const Measure l1 = measure(m, 1, kDirToEye, 60, 0.107, 12, 64, terms[t].edit);
            char what[64];
            std::snprintf(what, sizeof what, "needle L1, %s", terms[t].name);
            double c = 0;
            report(what, v.name, ref, l1, c, worst[t]);
        }
    }
    for (int t = 0; t < 3; ++t)
        std::printf("[lod-iso] needle level 1, %s: worst mean radiance %.1f %%\n", terms[t].name, 100 * worst[t]);
    // Measured worst 6.4 % (sky) and 8.7 % (sun diffuse), both in the "vertical" view lit
    // from behind, where level 0's octagonal prism shades differently from a cylinder (see
    // above; 6.0 % and 7.3 % with the prism's corners on the circle); before the caps were
    // shaded these were 16 % and 27 %. Specular: printed only (its values are 1e-4 of the
    // diffuse in most of these views).
    EXPECT_LT(worst[0], 0.09);
    EXPECT_LT(worst[1], 0.10);
}

// One cone of 16 needles: level 1 (2.3 px) and level 2 (0.86 px) against level 0.
TEST_F(LodIsolatedGl, OneConeLevels1And2MatchExplicit) {
    double wc1 = 0, wr1 = 0, wc2 = 0, wr2 = 0, wc2Oblique = 0, wr2Oblique = 0;
    for (const View& v : kViews) {
        const forest::TreeModel m = isolatedTwig(16, 1, v.axis);
        const Measure ref1 = measure(m, 0, kDirToEye, 60, 0.107, 12, 256);
        const Measure l1 = measure(m, 1, kDirToEye, 60, 0.107, 12, 64);
        report("cone, level 1 vs 0", v.name, ref1, l1, wc1, wr1);
        const Measure ref2 = measure(m, 0, kDirToEye, 60, 0.29, 6, 256);
        const Measure l2 = measure(m, 2, kDirToEye, 60, 0.29, 6, 16);
        report("cone, level 2 vs 0", v.name, ref2, l2, wc2, wr2);
        if (std::string(v.name) != "side") {
            wc2Oblique = std::max(wc2Oblique, std::abs(l2.coverage / ref2.coverage - 1));
            wr2Oblique = std::max(wr2Oblique, std::abs(l2.meanRadiance() / ref2.meanRadiance() - 1));
        }
    }
    std::printf("[lod-iso] cone level 1: worst coverage %.1f %%, radiance %.1f %%; level 2: %.1f %%, %.1f %%\n",
                100 * wc1, 100 * wr1, 100 * wc2, 100 * wr2);
    std::printf("[lod-iso] cone level 2 outside the exact side view: worst coverage %.1f %%, radiance %.1f %%\n",
                100 * wc2Oblique, 100 * wr2Oblique);
    // Level 2 with the union table: measured 2.3 % / 2.7 % outside the side view (it was
    // +28 % / 9 % with needleConeComposite). The exact side view of this unrolled cone is the
    // worst case: needle theta and pi - theta project onto one line, so the explicit union is
    // half the sum there, less than the roll-averaged table (+54 %; +92 % before); level 1's
    // independent strips share the error (+70 %). Asserted with a margin for llvmpipe.
    EXPECT_LT(wc2Oblique, 0.05);
    EXPECT_LT(wr2Oblique, 0.05);
    EXPECT_LT(wc2, 0.65);
    EXPECT_LT(wc1, 0.80);
}

// One twig of 8 cones: levels 1, 2, 3 against level 0.
TEST_F(LodIsolatedGl, OneTwigLevels1To3MatchExplicit) {
    double wc[4] = {0, 0, 0, 0}, wr[4] = {0, 0, 0, 0};
    const double pixel[4] = {0, 0.107, 0.29, 0.9};
    for (const View& v : kViews) {
        const forest::TreeModel m = isolatedTwig(16, 8, v.axis);
        for (int level = 1; level <= 3; ++level) {
            const int size = level == 3 ? 6 : 24 / level;
            const Measure ref = measure(m, 0, kDirToEye, 60, pixel[level], size, 256);
            const Measure lv = measure(m, level, kDirToEye, 60, pixel[level], size, 16);
            char what[64];
            std::snprintf(what, sizeof what, "twig, level %d vs 0", level);
            report(what, v.name, ref, lv, wc[level], wr[level]);
        }
    }
    for (int level = 1; level <= 3; ++level)
        std::printf("[lod-iso] twig level %d: worst coverage %.1f %%, radiance %.1f %%\n", level, 100 * wc[level],
                    100 * wr[level]);
    // Level 1 measured worst 12.8 % (side): its 1-pixel strips blend as independent layers;
    // with the strip overlap table (render::stripOverlapTable) 6.2 % (side), -5.5 % (oblique).
    EXPECT_LT(wc[1], 0.08);
    // With the twig overlap table (render::twigOverlapTable) level 2 measured 13.0 % and
    // level 3 14.2 % (both near-axis/away, where the table's marginal over A(M) .. A(M + 4)
    // over-estimated the union); with its far cone count F (A(F), marginal at F) 5.4 % and
    // 7.2 %; before the table 31.5 % and 52.9 %.
    EXPECT_LT(wc[2], 0.07);
    EXPECT_LT(wc[3], 0.09);
    EXPECT_LT(wr[1], 0.09);
    EXPECT_LT(wr[2], 0.12);
    // Level 3's mean radiance: -8.4 … -33.8 % with the twig medium's self-shadowing, which
    // neither level 0 nor level 2 has; without it (lod/twig_strip.frag) measured -0.8 … +7.1 %.
    EXPECT_LT(wr[3], 0.09);
}

// lod.twig_self_shadowing reaches level 3: with it the twig medium shadows its needles along
// the light, the same coverage and less light (seed §4.2.3); without it (the default) level 3
// is lit as the needles below it (OneTwigLevels1To3MatchExplicit).
TEST_F(LodIsolatedGl, TwigSelfShadowingIsAnOption) {
    const forest::TreeModel m = isolatedTwig(16, 8, kViews[1].axis);
    const auto shadowed = [](scene::Scene& s) { s.lod.twigSelfShadowing = true; };
    const Measure plain = measure(m, 3, kDirToEye, 60, 0.9, 6, 16);
    const Measure shadow = measure(m, 3, kDirToEye, 60, 0.9, 6, 16, shadowed);
    const double cov = shadow.coverage / plain.coverage - 1, rad = shadow.meanRadiance() / plain.meanRadiance() - 1;
    std::printf("[lod-iso] twig level 3 with self-shadowing vs without: coverage %+.2f %%, mean radiance %+.1f %%\n",
                100 * cov, 100 * rad);
    EXPECT_NEAR(cov, 0.0, 0.005);
    EXPECT_LT(rad, -0.05);
}
