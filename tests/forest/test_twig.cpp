// CPU only. The explicit needles of a twig: counts, angle to the axis, positions, azimuths.
#include <algorithm>
#include <cmath>
#include <numbers>

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include "forest/twig.hpp"

using namespace conifer::forest;

namespace {

NeedleCone pineCone(int n = 20) {
    NeedleParams p;
    p.needlesPerCone = n;
    return deriveNeedleCone(p, "test");
}

// Unsigned angular distance between two azimuths, in [0, π].
double azimuthDistance(double a, double b) {
    double d = std::fmod(std::abs(a - b), 2 * std::numbers::pi);
    return std::min(d, 2 * std::numbers::pi - d);
}

double azimuthOf(const Needle& n) { return std::atan2(-n.direction.z, n.direction.x); }

} // namespace

TEST(Twig, LocalNeedlesHaveConeGeometry) {
    const NeedleCone cone = pineCone();
    const int cones = 12;
    const auto needles = twigNeedlesLocal(cone, cones);
    ASSERT_EQ(needles.size(), static_cast<std::size_t>(cones * 20));
    const double phi = cone.params.needleAngleRad;
    const double gap = 2 * std::numbers::pi / 20;
    for (int k = 0; k < cones; ++k)
        for (int j = 0; j < 20; ++j) {
            const Needle& n = needles[static_cast<std::size_t>(k * 20 + j)];
            EXPECT_NEAR(glm::length(n.direction), 1.0, 1e-12);
            // Angle to the axis (+Y) is φ.
            EXPECT_NEAR(std::acos(n.direction.y), phi, 1e-6);
            // Base on the axis at (k + ½)·dh.
            EXPECT_NEAR(n.base.x, 0, 1e-15);
            EXPECT_NEAR(n.base.z, 0, 1e-15);
            EXPECT_NEAR(n.base.y, (k + 0.5) * cone.coneSpacingWorld, 1e-15);
            EXPECT_EQ(n.lengthWorld, cone.params.needleLengthWorld);
            EXPECT_EQ(n.radiusWorld, cone.params.needleRadiusWorld);
            // Azimuth as documented, and evenly spaced within the cone.
            EXPECT_NEAR(azimuthDistance(azimuthOf(n), needleAzimuthRad(cone, k, j)), 0, 1e-9);
            const Needle& next = needles[static_cast<std::size_t>(k * 20 + (j + 1) % 20)];
            EXPECT_NEAR(azimuthDistance(azimuthOf(n), azimuthOf(next)), gap, 1e-9);
        }
    EXPECT_NEAR(twigLengthWorld(cone, cones), cones * cone.coneSpacingWorld, 1e-15);
}

// Needles of successive cones don't line up (golden-ratio rotation: 0.382 of a gap at least)
// and no two cones of a 64-cone twig coincide.
TEST(Twig, SuccessiveConesAreRotated) {
    const NeedleCone cone = pineCone(16);
    const double gap = 2 * std::numbers::pi / 16;
    const auto minDistance = [&](int k1, int k2) {
        double d = 10;
        for (int j1 = 0; j1 < 16; ++j1)
            for (int j2 = 0; j2 < 16; ++j2)
                d = std::min(d, azimuthDistance(needleAzimuthRad(cone, k1, j1),
                                                needleAzimuthRad(cone, k2, j2)));
        return d / gap;
    };
    double worstAny = 10;
    for (int k = 0; k + 1 < 64; ++k) {
        EXPECT_GE(minDistance(k, k + 1), 0.38) << "cones " << k << ", " << k + 1;
        for (int k2 = k + 1; k2 < 64; ++k2) worstAny = std::min(worstAny, minDistance(k, k2));
    }
    EXPECT_GT(worstAny, 1e-3);
}

TEST(Twig, PlacedNeedlesFollowTheTwigFrame) {
    const NeedleCone cone = pineCone();
    TwigPlacement twig;
    twig.base = {1, 2, 3};
    twig.axis = glm::normalize(glm::dvec3(1, 1, 0));
    twig.reference = glm::normalize(glm::dvec3(-1, 1, 0.0));
    twig.coneCount = 5;
    const auto local = twigNeedlesLocal(cone, 5);
    const auto placed = twigNeedles(cone, twig);
    ASSERT_EQ(local.size(), placed.size());
    const glm::dvec3 e2 = glm::cross(twig.axis, twig.reference);
    for (std::size_t i = 0; i < placed.size(); ++i) {
        const Needle& n = placed[i];
        EXPECT_NEAR(std::acos(glm::dot(n.direction, twig.axis)), cone.params.needleAngleRad, 1e-6);
        // Local (x, y, −z) are the components on (reference, axis, axis × reference).
        EXPECT_NEAR(glm::dot(n.direction, twig.reference), local[i].direction.x, 1e-12);
        EXPECT_NEAR(glm::dot(n.direction, twig.axis), local[i].direction.y, 1e-12);
        EXPECT_NEAR(glm::dot(n.direction, e2), -local[i].direction.z, 1e-12);
        EXPECT_NEAR(glm::length(n.base - twig.base - twig.axis * local[i].base.y), 0, 1e-12);
    }
}
