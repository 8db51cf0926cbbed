#include "forest/twig.hpp"

#include <cassert>
#include <cmath>
#include <numbers>

#include <glm/geometric.hpp>

namespace conifer::forest {

namespace {

// The golden-ratio conjugate: the most irrational rotation, so the cone offsets frac(k·g)
// stay evenly spread for any number of cones (Weyl sequence).
constexpr double kGoldenConjugate = 0.6180339887498949;

// The needles of one twig in an orthonormal frame (reference e1, e2 = axis × e1, axis).
std::vector<Needle> enumerate(const NeedleCone& cone, int coneCount, double spacing,
                              const glm::dvec3& base, const glm::dvec3& axis,
                              const glm::dvec3& e1) {
    assert(coneCount >= 0);
    const glm::dvec3 e2 = glm::cross(axis, e1);
    const int n = cone.params.needlesPerCone;
    const double cosPhi = std::cos(cone.params.needleAngleRad);
    const double sinPhi = std::sin(cone.params.needleAngleRad);
    std::vector<Needle> needles;
    needles.reserve(static_cast<std::size_t>(coneCount) * static_cast<std::size_t>(n));
    for (int k = 0; k < coneCount; ++k) {
        const glm::dvec3 apex = base + axis * ((k + 0.5) * spacing);
        for (int j = 0; j < n; ++j) {
            const double theta = needleAzimuthRad(cone, k, j);
            Needle needle;
            needle.base = apex;
            needle.direction =
                cosPhi * axis + sinPhi * (std::cos(theta) * e1 + std::sin(theta) * e2);
            needle.lengthWorld = cone.params.needleLengthWorld;
            needle.radiusWorld = cone.params.needleRadiusWorld;
            needles.push_back(needle);
        }
    }
    return needles;
}

} // namespace

double coneApexHeightWorld(const NeedleCone& cone, int coneIndex) {
    return (coneIndex + 0.5) * cone.coneSpacingWorld;
}

double needleAzimuthRad(const NeedleCone& cone, int coneIndex, int needleIndex) {
    const double offset = std::fmod(coneIndex * kGoldenConjugate, 1.0);
    return 2 * std::numbers::pi * (needleIndex + offset) / cone.params.needlesPerCone;
}

double twigLengthWorld(const NeedleCone& cone, int coneCount) {
    return coneCount * cone.coneSpacingWorld;
}

std::vector<Needle> twigNeedlesLocal(const NeedleCone& cone, int coneCount) {
    return enumerate(cone, coneCount, cone.coneSpacingWorld, glm::dvec3(0.0),
                     glm::dvec3(0.0, 1.0, 0.0),
                     glm::dvec3(1.0, 0.0, 0.0));
}

std::vector<Needle> twigNeedles(const NeedleCone& cone, const TwigPlacement& twig) {
    return enumerate(cone, twig.coneCount, twigConeSpacingWorld(cone, twig), twig.base, twig.axis,
                     twig.reference);
}

double twigConeSpacingWorld(const NeedleCone& cone, const TwigPlacement& twig) {
    return twig.coneSpacingWorld > 0 ? twig.coneSpacingWorld : cone.coneSpacingWorld;
}

} // namespace conifer::forest
