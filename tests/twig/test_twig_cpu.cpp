// CPU tests of the explicit-needle twig ray caster: it must be right before it can judge the
// shader. First order (sparse twig): opacity = Σ projected needle areas / band area, exactly.
#include "twig/explicit_twig.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>

#include <glm/geometric.hpp>

namespace {

using namespace conifer::twigtest;
constexpr double kPi = 3.14159265358979323846;

glm::dvec3 dirFromAngles(double fromAxisDeg, double azimuthDeg) {
    const double t = fromAxisDeg * kPi / 180, p = azimuthDeg * kPi / 180;
    return {std::sin(t) * std::cos(p), std::sin(t) * std::sin(p), std::cos(t)};
}

// Σ over one period of the needles' projected areas (side 2 r l s_v, caps π r² |c_v|), averaged
// over the even and odd (rotated) cones, divided by the band area 2R·dh·s_V.
double firstOrderOpacity(const TwigGeometry& g, glm::dvec3 V) {
    const int n = g.needlesPerCone;
    double area = 0;
    for (int parity = 0; parity < 2; ++parity) {
        for (int j = 0; j < n; ++j) {
            const double th = 2 * kPi * j / n + parity * kPi / n;
            const glm::dvec3 a(std::sin(g.coneAngle) * std::cos(th),
                               std::sin(g.coneAngle) * std::sin(th), std::cos(g.coneAngle));
            const double cv = glm::dot(a, V);
            area += 0.5 * (2 * g.needleRadius * g.needleLength * std::sqrt(1 - cv * cv) +
                           kPi * g.needleRadius * g.needleRadius * std::abs(cv));
        }
    }
    const double sV = std::sqrt(V.x * V.x + V.y * V.y);
    return area / (2 * g.twigRadius() * g.coneSpacing * sV);
}

TEST(TwigTruthCpu, SparseTwigOpacityIsTheSumOfNeedleAreas) {
    // One needle per cone: two needles of one cone whose plane contains V coincide on screen
    // (a real overlap of O(1), not a first-order effect: see docs/twig.md), so the exact
    // first-order check needs cones without pairs.
    const TwigGeometry g = twigWithDensity(0.003, 1.0, 1);
    for (double thetaV : {90.0, 60.0, 30.0}) {
        const glm::dvec3 V = dirFromAngles(thetaV, 45);
        RayCastOptions o;
        o.samplesAcross = 4000;
        o.samplesAlong = 400;
        o.shadows = false;
        o.averageRoll = false;
        const TwigBandAverage cast = rayCastTwig(g, V, V, 10, o);
        const double expect = firstOrderOpacity(g, V);
        std::printf("sparse twig, V at %4.0f deg: ray cast %.5f, sum of needle areas %.5f (%+.2f %%)\n",
                    thetaV, cast.opacity, expect, 100 * (cast.opacity / expect - 1));
        // Overlaps near the apex are O(r/l); noise 1/√hits ≈ 1 % (≈ 9000 hits).
        EXPECT_NEAR(cast.opacity / expect, 1.0, 0.04);
    }
}

TEST(TwigTruthCpu, UnshadowedDiffuseOfSparseTwigMatchesNeedleIntegral) {
    // Sparse twig, shadows off: band diffuse = Σ 2 r l s_v R_d / band area, with the exact
    // needle form s_v R_d = ¼(|P| + (π − atan2(|P|, Q))·Q) (math-notes, Eq 2 corrected), and
    // the caps' (a·L)+ (a·V)+ π r² terms.
    const TwigGeometry g = twigWithDensity(0.003, 1.0, 1);
    const glm::dvec3 V = dirFromAngles(80, 45), L = dirFromAngles(50, 120);
    double sum = 0;
    const int n = g.needlesPerCone;
    for (int parity = 0; parity < 2; ++parity) {
        for (int j = 0; j < n; ++j) {
            const double th = 2 * kPi * j / n + parity * kPi / n;
            const glm::dvec3 a(std::sin(g.coneAngle) * std::cos(th),
                               std::sin(g.coneAngle) * std::sin(th), std::cos(g.coneAngle));
            const double P = glm::dot(glm::cross(V, L), a);
            const double Q = glm::dot(V, L) - glm::dot(V, a) * glm::dot(L, a);
            const double svRd = 0.25 * (std::abs(P) + (kPi - std::atan2(std::abs(P), Q)) * Q);
            const double cap = kPi * g.needleRadius * g.needleRadius *
                               (glm::dot(a, V) * glm::dot(a, L) > 0
                                    ? std::abs(glm::dot(a, V) * glm::dot(a, L))
                                    : 0.0);
            sum += 0.5 * (2 * g.needleRadius * g.needleLength * svRd + cap);
        }
    }
    const double expect = sum / (2 * g.twigRadius() * g.coneSpacing * std::sqrt(V.x * V.x + V.y * V.y));
    RayCastOptions o;
    o.samplesAcross = 4000;
    o.samplesAlong = 400;
    o.shadows = false;
        o.averageRoll = false;
    const TwigBandAverage cast = rayCastTwig(g, V, L, 10, o);
    std::printf("sparse twig diffuse: ray cast %.5f, needle integral %.5f (%+.2f %%)\n",
                cast.diffuse, expect, 100 * (cast.diffuse / expect - 1));
    EXPECT_NEAR(cast.diffuse / expect, 1.0, 0.04);
}

TEST(TwigTruthCpu, HotSpotHasNoShadowAndShadowsDarkenOtherwise) {
    // L = V: every visible point is lit (its shadow ray is its eye ray reversed).
    const TwigGeometry g = realisticPineTwig();
    const glm::dvec3 V = dirFromAngles(80, 0);
    RayCastOptions with, without;
    without.shadows = false;
    const TwigBandAverage a = rayCastTwig(g, V, V, 20, with);
    const TwigBandAverage b = rayCastTwig(g, V, V, 20, without);
    std::printf("pine twig L = V: opacity %.4f, diffuse shadowed %.5f, unshadowed %.5f\n",
                a.opacity, a.diffuse, b.diffuse);
    EXPECT_NEAR(a.diffuse, b.diffuse, 1e-3 * b.diffuse);
    const glm::dvec3 L = dirFromAngles(80, 90);
    const TwigBandAverage c = rayCastTwig(g, V, L, 20, with);
    const TwigBandAverage d = rayCastTwig(g, V, L, 20, without);
    std::printf("pine twig L ⟂ V: diffuse shadowed %.5f, unshadowed %.5f\n", c.diffuse, d.diffuse);
    EXPECT_LT(c.diffuse, 0.9 * d.diffuse);
}

TEST(TwigTruthCpu, RayCastIsFastEnough) {
    const TwigGeometry g = realisticPineTwig();
    const auto t0 = std::chrono::steady_clock::now();
    long rays = 0;
    for (int i = 0; i < 10; ++i) {
        rays += rayCastTwig(g, dirFromAngles(90 - 8 * i, 0), dirFromAngles(40 + 5 * i, 70), 20).raysCast;
    }
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("ray cast: 10 configurations, %ld rays, %.3f s (%.2f Mrays/s)\n", rays, s, rays / s * 1e-6);
    EXPECT_LT(s / 10, 0.25);
}

} // namespace
