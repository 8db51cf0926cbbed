// CPU only. The derived quantities of seed §4.2 (R, 2πR/N, dh, A) against measurements of the
// explicit needles that twig.hpp enumerates, and the validation of NeedleParams.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include <glm/geometric.hpp>
#include <glm/vec2.hpp>
#include <gtest/gtest.h>

#include "core/error.hpp"
#include "core/rng.hpp"
#include "forest/needle_cone.hpp"
#include "forest/twig.hpp"

using namespace conifer;
using namespace conifer::forest;

namespace {

double distanceToAxis(const glm::dvec3& p) { return std::hypot(p.x, p.z); }

} // namespace

TEST(NeedleCone, RimRadiusAndSpacingMatchEnumeratedNeedles) {
    NeedleParams p; // 16 needles, l = 5 cm, φ = 45°
    const NeedleCone cone = deriveNeedleCone(p, "test");
    const auto needles = twigNeedlesLocal(cone, 3);
    ASSERT_EQ(needles.size(), 48u);
    for (int k = 0; k < 3; ++k) {
        for (int j = 0; j < 16; ++j) {
            const Needle& n = needles[static_cast<std::size_t>(k * 16 + j)];
            // R = l sin φ: the tip's distance from the axis.
            EXPECT_NEAR(distanceToAxis(n.tip()), cone.rimRadiusWorld, 1e-12);
            EXPECT_NEAR(n.tip().y - n.base.y, cone.axialReachWorld, 1e-12);
            // 2πR/N: the arc between neighbouring tips on the rim.
            const Needle& next = needles[static_cast<std::size_t>(k * 16 + (j + 1) % 16)];
            const double cosArc = glm::dot(glm::normalize(glm::dvec2(n.tip().x, n.tip().z)),
                                           glm::normalize(glm::dvec2(next.tip().x, next.tip().z)));
            EXPECT_NEAR(cone.rimRadiusWorld * std::acos(std::clamp(cosArc, -1.0, 1.0)),
                        cone.rimSpacingWorld, 1e-9);
        }
        // dh: apexes of successive cones.
        if (k > 0) {
            EXPECT_NEAR(needles[static_cast<std::size_t>(k * 16)].base.y -
                            needles[static_cast<std::size_t>((k - 1) * 16)].base.y,
                        cone.coneSpacingWorld, 1e-12);
        }
    }
    EXPECT_DOUBLE_EQ(cone.coneSpacingWorld, cone.rimSpacingWorld); // auto dh = 2πR/N
    EXPECT_NEAR(cone.rimRadiusWorld, 0.05 * std::sqrt(0.5), 1e-15);

    p.coneSpacingWorld = 0.004;
    EXPECT_DOUBLE_EQ(deriveNeedleCone(p, "test").coneSpacingWorld, 0.004);
}

// A = 2Nr/(πR) is the mean coverage of the cone's lateral surface. Measure it: sample points
// uniformly by area on the surface (slant s = l√u, azimuth uniform) and count how many needle
// cylinders (radius r around the enumerated axes) contain each. The mean count must be A; the
// covered fraction (count >= 1) must be A − A²/4, the strips overlapping near the apex.
TEST(NeedleCone, CoverageMatchesSampledConeSurface) {
    struct Case {
        int n;
        double r;
        double phiDeg;
    };
    for (const Case c : {Case{16, 0.0005, 45}, Case{20, 0.0005, 30}, Case{40, 0.001, 60}}) {
        NeedleParams p;
        p.needlesPerCone = c.n;
        p.needleRadiusWorld = c.r;
        p.needleAngleRad = c.phiDeg * std::numbers::pi / 180;
        const NeedleCone cone = deriveNeedleCone(p, "test");
        const auto needles = twigNeedlesLocal(cone, 1);
        const double l = p.needleLengthWorld;
        const double cosPhi = std::cos(p.needleAngleRad), sinPhi = std::sin(p.needleAngleRad);
        Rng rng(42);
        const int samples = 400000;
        double sum = 0, sum2 = 0, covered = 0;
        for (int i = 0; i < samples; ++i) {
            const double s = l * std::sqrt(rng.uniform());
            const double theta = rng.uniform(0, 2 * std::numbers::pi);
            const glm::dvec3 q = needles[0].base + s * glm::dvec3(sinPhi * std::cos(theta), cosPhi,
                                                -sinPhi * std::sin(theta));
            int count = 0;
            for (const Needle& nd : needles) {
                const double t = glm::dot(q - nd.base, nd.direction);
                const glm::dvec3 off = q - nd.base - t * nd.direction;
                if (t >= 0 && t <= nd.lengthWorld && glm::dot(off, off) < c.r * c.r) ++count;
            }
            sum += count;
            sum2 += double(count) * count;
            covered += count > 0;
        }
        const double mean = sum / samples;
        const double sigma = std::sqrt((sum2 / samples - mean * mean) / samples);
        const double a = cone.coverage;
        const double fraction = covered / samples;
        const double sigmaF = std::sqrt(fraction * (1 - fraction) / samples);
        std::printf("N=%d r=%g phi=%g: A=%.5f measured mean %.5f (+-%.5f), covered %.5f vs "
                    "A-A^2/4=%.5f (+-%.5f)\n",
                    c.n, c.r, c.phiDeg, a, mean, sigma, fraction, a - a * a / 4, sigmaF);
        EXPECT_NEAR(mean, a, 4 * sigma + 1e-3 * a);
        EXPECT_NEAR(fraction, a - a * a / 4, 4 * sigmaF + 1e-3 * a);
    }
}

TEST(NeedleCone, BadParametersNameTheirKey) {
    const auto expectKey = [](NeedleParams p, const std::string& key) {
        try {
            deriveNeedleCone(p, "scene.json: trees[0].needles");
            ADD_FAILURE() << "no error for " << key;
        } catch (const InputError& e) {
            EXPECT_EQ(e.where(), "scene.json: trees[0].needles." + key) << e.what();
            EXPECT_FALSE(e.reason().empty());
        }
    };
    NeedleParams p;
    p.needlesPerCone = 0;
    expectKey(p, "needlesPerCone");
    p = {};
    p.needlesPerCone = 100000;
    expectKey(p, "needlesPerCone");
    p = {};
    p.needleLengthWorld = -1;
    expectKey(p, "needleLengthWorld");
    p = {};
    p.needleLengthWorld = std::nan("");
    expectKey(p, "needleLengthWorld");
    p = {};
    p.needleRadiusWorld = 0;
    expectKey(p, "needleRadiusWorld");
    p = {};
    p.needleRadiusWorld = 0.06; // thicker than long
    expectKey(p, "needleRadiusWorld");
    p = {};
    p.needleAngleRad = 0;
    expectKey(p, "needleAngleRad");
    p = {};
    p.needleAngleRad = std::numbers::pi / 2;
    expectKey(p, "needleAngleRad");
    p = {};
    p.coneSpacingWorld = -0.01;
    expectKey(p, "coneSpacingWorld");
    p = {};
    p.coneSpacingWorld = INFINITY;
    expectKey(p, "coneSpacingWorld");
    p = {};
    p.needlesPerCone = 200; // A = 2·200·0.0005/(π·0.0354) = 1.8
    expectKey(p, "needleRadiusWorld");
}
