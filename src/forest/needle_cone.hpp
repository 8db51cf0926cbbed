#pragma once
// A needle cone (seed §4.2): N needles of length l and radius r leave one point of the twig
// axis at the angle φ to the axis, evenly spread in azimuth; successive cones are dh apart
// along the axis. This header is the one place where the derived quantities R, A and dh are
// computed; the twig enumeration, the counts and the shaders' uniforms all read them from here.
#include <string>

#include "forest/limits.hpp"

namespace conifer::forest {

struct NeedleParams {
    int needlesPerCone = 16;           // N
    double needleLengthWorld = 0.05;   // l, metres
    double needleRadiusWorld = 0.0005; // r, metres
    double needleAngleRad = 0.7853981633974483; // φ, angle between needle and twig axis (45°)
    double coneSpacingWorld = 0;       // dh, metres along the twig axis; 0 = auto, 2πR/N

    bool operator==(const NeedleParams&) const = default;
};

// The quantities of seed §4.2 that follow from NeedleParams.
struct NeedleCone {
    NeedleParams params;
    // R = l·sin φ: the radius of the cone's rim, i.e. the length of a needle projected on the
    // plane normal to the twig axis (seed §4.2, item 3).
    double rimRadiusWorld = 0;
    // l·cos φ: how far a needle reaches along the twig axis beyond its cone's apex.
    double axialReachWorld = 0;
    // 2πR/N: the spacing of the needle tips along the rim (seed §4.2, item 4).
    double rimSpacingWorld = 0;
    // dh: distance between successive cones along the axis; 2πR/N when not given (item 5,
    // which makes the needle tips a square lattice of side dh on the twig's cylinder).
    double coneSpacingWorld = 0;
    // A = 2Nr/(πR) (seed §4.2, item 6): the mean coverage of the cone's lateral surface (area
    // πRl) by N needle strips of width 2r and length l, i.e. the mean number of needles over a
    // point of that surface. The covered fraction (overlaps counted once) is A − A²/4, because
    // the strips overlap near the apex; tests/forest measure both.
    double coverage = 0;
};

// Validates `params` and derives the §4.2 quantities. `where` names the parameters for errors
// (e.g. "scene.json: trees[0].needles"); each failing key is reported as where + "." + key.
// Throws InputError when N < 1 or N > limits.maxNeedlesPerCone, l or r not finite and > 0,
// r >= l, φ not in (0, π/2), dh < 0 or not finite, or A > 1 (needles wider than the rim gaps
// everywhere: the cone would be more than opaque, which no level of the model describes).
NeedleCone deriveNeedleCone(const NeedleParams& params, const std::string& where,
                            const ForestLimits& limits = {});

} // namespace conifer::forest
