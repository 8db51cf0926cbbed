#include "forest/needle_cone.hpp"

#include <cmath>
#include <numbers>
#include <sstream>

#include "core/error.hpp"

namespace conifer::forest {

namespace {

std::string key(const std::string& where, const char* name) {
    return where.empty() ? std::string(name) : where + "." + name;
}

std::string num(double v) {
    std::ostringstream s;
    s.precision(9);
    s << v;
    return s.str();
}

} // namespace

NeedleCone deriveNeedleCone(const NeedleParams& p, const std::string& where,
                            const ForestLimits& limits) {
    // Validate before deriving: every derived quantity divides by N or R.
    if (p.needlesPerCone < 1 || p.needlesPerCone > limits.maxNeedlesPerCone)
        throw InputError(key(where, "needlesPerCone"),
                         "is " + std::to_string(p.needlesPerCone) + ", expected 1.." +
                             std::to_string(limits.maxNeedlesPerCone));
    if (!std::isfinite(p.needleLengthWorld) || p.needleLengthWorld <= 0)
        throw InputError(key(where, "needleLengthWorld"),
                         "is " + num(p.needleLengthWorld) + ", expected a length > 0 (metres)");
    if (!std::isfinite(p.needleRadiusWorld) || p.needleRadiusWorld <= 0)
        throw InputError(key(where, "needleRadiusWorld"),
                         "is " + num(p.needleRadiusWorld) + ", expected a radius > 0 (metres)");
    if (p.needleRadiusWorld >= p.needleLengthWorld)
        throw InputError(key(where, "needleRadiusWorld"),
                         "is " + num(p.needleRadiusWorld) +
                             ", expected less than the needle length " +
                             num(p.needleLengthWorld) + " (a needle is a thin cylinder)");
    if (!std::isfinite(p.needleAngleRad) || p.needleAngleRad <= 0 ||
        p.needleAngleRad >= std::numbers::pi / 2)
        throw InputError(key(where, "needleAngleRad"),
                         "is " + num(p.needleAngleRad) +
                             ", expected an angle to the twig axis in (0, pi/2) radians");
    if (!std::isfinite(p.coneSpacingWorld) || p.coneSpacingWorld < 0)
        throw InputError(key(where, "coneSpacingWorld"),
                         "is " + num(p.coneSpacingWorld) +
                             ", expected a spacing >= 0 (metres; 0 = 2*pi*R/N)");

    NeedleCone c;
    c.params = p;
    const double n = p.needlesPerCone;
    const double l = p.needleLengthWorld;
    const double r = p.needleRadiusWorld;
    // seed §4.2 item 3: the needle projected on the plane normal to the axis.
    c.rimRadiusWorld = l * std::sin(p.needleAngleRad);
    c.axialReachWorld = l * std::cos(p.needleAngleRad);
    // seed §4.2 item 4: tip spacing along the rim.
    c.rimSpacingWorld = 2 * std::numbers::pi * c.rimRadiusWorld / n;
    // seed §4.2 item 5: dh = 2πR/N unless given.
    c.coneSpacingWorld = p.coneSpacingWorld > 0 ? p.coneSpacingWorld : c.rimSpacingWorld;
    // seed §4.2 item 6: strip area N·2r·l over the cone's lateral area π·R·l.
    c.coverage = 2 * n * r / (std::numbers::pi * c.rimRadiusWorld);
    if (c.coverage > 1)
        throw InputError(key(where, "needleRadiusWorld"),
                         "gives a cone coverage A = 2Nr/(pi R) = " + num(c.coverage) +
                             " > 1 (N = " + std::to_string(p.needlesPerCone) + ", r = " + num(r) +
                             ", R = " + num(c.rimRadiusWorld) +
                             "): the needles would overlap all around the rim");
    return c;
}

} // namespace conifer::forest
