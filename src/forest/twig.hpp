#pragma once
// A twig (seed §4.2, §4.2.3): needle cones stacked along a straight axis. This is the single
// definition of where the needles of a twig are; the explicit-needle ground truth (level 0),
// the needle-cone level and the twig level all derive from it.
//
// Twig-local space: the axis is +Y, the azimuth reference is +X, and azimuths θ turn from +X
// towards axis × reference = −Z, so (reference, axis × reference, axis) is right-handed.
// Cone k (k = 0 .. coneCount−1) has its apex on the axis at height (k + ½)·dh (dh, or the
// twig's own TwigPlacement::coneSpacingWorld), so a twig of n
// cones fills [0, n·dh] along its axis and twigs placed end to end tile without a seam; the
// needles of the last cone reach l·cos φ beyond n·dh. Needle j of cone k points along
//     d = cos φ · axis + sin φ · (cos θ_kj · reference + sin θ_kj · (axis × reference)),
//     θ_kj = 2π (j + frac(k·g)) / N,   g = (√5 − 1)/2,
// i.e. each cone is turned by a golden-ratio fraction of the needle spacing relative to the
// one below: successive cones are offset by 0.618 of a gap and no two cones of a twig line up
// exactly (a fixed half-gap alternation would make cones k and k+2 coincide).
#include <vector>

#include <glm/vec3.hpp>

#include "forest/needle_cone.hpp"

namespace conifer::forest {

// One explicit needle: a capped cylinder from `base` along `direction`.
struct Needle {
    glm::dvec3 base{0.0};      // apex of its cone, on the twig axis
    glm::dvec3 direction{0.0}; // unit
    double lengthWorld = 0;
    double radiusWorld = 0;

    glm::dvec3 tip() const { return base + direction * lengthWorld; }
};

// Where a twig sits in a tree (tree space, metres).
struct TwigPlacement {
    glm::dvec3 base{0.0};      // start of the twig axis
    glm::dvec3 axis{0.0, 1.0, 0.0};      // unit, along which the cones stack
    glm::dvec3 reference{1.0, 0.0, 0.0}; // unit, perpendicular to axis: azimuth 0 of the needles
    int coneCount = 0;
    // Apex-to-apex distance of this twig's cones; 0 = the tree's dh (NeedleCone). The turtle
    // sets it for L1(n, N, length), which spreads n cones over `length`.
    double coneSpacingWorld = 0;
};

// The cone spacing `twig` actually uses (its own, or the tree's dh).
double twigConeSpacingWorld(const NeedleCone& cone, const TwigPlacement& twig);

// Height of cone k's apex above the twig base: (k + ½)·dh.
double coneApexHeightWorld(const NeedleCone& cone, int coneIndex);
// Azimuth θ_kj of needle j of cone k, radians in [0, 2π).
double needleAzimuthRad(const NeedleCone& cone, int coneIndex, int needleIndex);
// Length of the twig axis that n cones occupy: n·dh.
double twigLengthWorld(const NeedleCone& cone, int coneCount);

// All needles of a twig of `coneCount` cones in twig-local space, cone by cone, needle by
// needle (index k·N + j).
std::vector<Needle> twigNeedlesLocal(const NeedleCone& cone, int coneCount);
// The same needles placed by `twig` (its base, axis, reference, coneCount and spacing):
// needle i is local needle i with (x, y, −z) read on (reference, axis, axis × reference).
std::vector<Needle> twigNeedles(const NeedleCone& cone, const TwigPlacement& twig);

} // namespace conifer::forest
