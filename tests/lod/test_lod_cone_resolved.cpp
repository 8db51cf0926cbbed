// Level 2's resolved cones (glsl/lod/cone_resolved.*: the eye ray meets the cone, the needle
// density and the needle shader at the hit) against level 0 on one isolated cone, larger
// than a pixel, seen from five directions; and on both sides of the switch from sprites
// (kResolvedConePixels), each against level 0. Coverage and radiance apart, as in
// test_lod_isolated (black and white sky). Figures printed ("[cone-res] ...", docs/lod.md).
#include "forest/needle_cone.hpp"
#include "render/frame_renderer.hpp"
#include "render/lod_pass.hpp"
#include "render/offscreen.hpp"
#include "scene/scene.hpp"
#include "world/world.hpp"

#include "lod_isolated.hpp"
#include "lod_test_scene.hpp"
#include "support/gl_suite.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <glm/trigonometric.hpp>
#include <string>

using namespace conifer;

namespace {

class ConeResolvedGl : public conifer::testing::GlSuite {
protected:
    // The cone (one twig of one cone) at `level`, its rim 2R = `conePixels` pixels across.
    lodtest::Measure measure(glm::dvec3 axis, int level, double conePixels, render::FrameStats* stats = nullptr) {
        const forest::TreeModel m = lodtest::isolatedTwig(16, 1, axis);
        const double pixelWorld = 2 * m.cone.rimRadiusWorld / conePixels;
        const int size = static_cast<int>(std::ceil(2.5 * conePixels)) + 4;
        // Level 0 finer (needles 0.2 px wide at 14 px cones become >= 3 px), 1 spp per fine pixel.
        const int scale = level == 0 ? std::max(4, static_cast<int>(std::ceil(48.0 / conePixels))) : 1;
        return lodtest::measureIsolated(*shaders_, m, level, {0, 0, 1}, 60, pixelWorld, size, level == 0 ? 1 : 16, scale,
                                        stats);
    }
};

const struct {
    const char* name;
    glm::dvec3 axis;
} kViews[] = {{"side", {std::cos(glm::radians(20.0)), std::sin(glm::radians(20.0)), 0}},
              {"oblique", {0.6, 0.3, 0.75}},
              {"near-axis", {0.1, 0.34, 0.95}},
              {"away", {0.3, 0.2, -0.9}},
              {"vertical", {0.05, 1, 0.1}}};

} // namespace

// Cones of 3.5 to 28 pixels: drawn resolved, their coverage and mean radiance against the
// explicit needles.
TEST_F(ConeResolvedGl, LargeConesMatchExplicitNeedles) {
    double worstCov = 0, worstRad = 0, sideCov = 0, nearSideCov = 0;
    for (double px : {3.5, 14.0, 28.0})
    for (const auto& v : kViews) {
        render::FrameStats st;
        const lodtest::Measure ref = measure(v.axis, 0, px);
        const lodtest::Measure res = measure(v.axis, 2, px, &st);
        ASSERT_EQ(st.conesResolved, 1u) << "a " << px << "-pixel cone must be drawn resolved";
        const double cov = res.coverage / ref.coverage - 1, rad = res.meanRadiance() / ref.meanRadiance() - 1;
        const std::string name = v.name;
        if (name == "side") {
            sideCov = std::max(sideCov, std::abs(cov));
        } else if (name == "vertical") {
            nearSideCov = std::max(nearSideCov, std::abs(cov));
        } else {
            worstCov = std::max(worstCov, std::abs(cov));
            worstRad = std::max(worstRad, std::abs(rad));
        }
        std::printf("[cone-res] %4.1f px cone, %-9s coverage %+6.1f %%, mean radiance %+6.1f %% (ref %.2f px)\n", px,
                    v.name, 100 * cov, 100 * rad, ref.coverage);
    }
    std::printf("[cone-res] resolved cones: worst coverage %.1f %%, radiance %.1f %% (oblique, near-axis, away); "
                "coverage %.1f %% at 84 deg to the axis, %.1f %% in the exact side view\n",
                100 * worstCov, 100 * worstRad, 100 * nearSideCov, 100 * sideCov);
    // Measured 3.6 % / 7.0 %; at 84 deg -5 .. -16 % (the density model's front-back and limb
    // saturation overlap exceeds the needles' own there); the exact side view of this unrolled
    // cone projects needles theta and pi - theta onto one line, which the sprites' union table
    // (roll-averaged) misses alike (+48 % for the sprite at 2.9 px). Margins for llvmpipe.
    EXPECT_LT(worstCov, 0.06);
    EXPECT_LT(worstRad, 0.09);
    EXPECT_LT(nearSideCov, 0.20);
    EXPECT_LT(sideCov, 0.45);
}

// Just below and just above the switch: the sprite and the resolved cone, each against level
// 0 at its size; the jump a tree makes when its nearest cones cross kResolvedConePixels is
// the difference of the two errors.
TEST_F(ConeResolvedGl, SwitchFromSpritesIsSmall) {
    const double below = 0.97 * render::kResolvedConePixels, above = 1.03 * render::kResolvedConePixels;
    double worstJump = 0;
    for (const auto& v : kViews) {
        render::FrameStats sb, sa;
        const lodtest::Measure spriteRef = measure(v.axis, 0, below), sprite = measure(v.axis, 2, below, &sb);
        const lodtest::Measure resolvedRef = measure(v.axis, 0, above), resolved = measure(v.axis, 2, above, &sa);
        ASSERT_EQ(sb.conesResolved, 0u);
        ASSERT_EQ(sa.conesResolved, 1u);
        const double es = sprite.coverage / spriteRef.coverage - 1, er = resolved.coverage / resolvedRef.coverage - 1;
        const double rs = sprite.meanRadiance() / spriteRef.meanRadiance() - 1;
        const double rr = resolved.meanRadiance() / resolvedRef.meanRadiance() - 1;
        if (std::string(v.name) != "side") worstJump = std::max(worstJump, std::abs(er - es));
        std::printf("[cone-res] switch, %-9s sprite coverage %+6.1f %% radiance %+6.1f %% | resolved %+6.1f %% %+6.1f %%\n",
                    v.name, 100 * es, 100 * rs, 100 * er, 100 * rr);
    }
    std::printf("[cone-res] switch at %.1f px: worst coverage jump %.1f %% outside the exact side view\n",
                render::kResolvedConePixels, 100 * worstJump);
    // Measured 11.8 % (at 84 deg to the axis; 2.6 .. 6.9 % in the other views).
    EXPECT_LT(worstJump, 0.16);
}

