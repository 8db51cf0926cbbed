#pragma once
// The truth for the twig level (seed §4.2.3): a twig of explicit needles, each a real capped
// cylinder, stacked in cones along the twig axis, ray cast with shadow rays through the same
// needles. No homogenisation, no medium: this is what the analytic twig shader must reproduce.
//
// Space: twig axis = +z through the origin. Cone k has its apex at z = k·dh; its needles leave
// the apex at angle φ to the axis, at azimuths θ_j = 2πj/N (+π/N on odd cones: successive cones
// are rotated by half a needle spacing). Needle j of cone k is the capped cylinder of radius r
// around the segment apex + s·a(θ_j), s in [0, l], a(θ) = cos φ z + sin φ (cos θ x + sin θ y).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <glm/vec3.hpp>

namespace conifer::twigtest {

// Unit direction at `fromAxisDeg` from the twig axis (+z), azimuth `azimuthDeg` from +x.
inline glm::dvec3 dirFromAngles(double fromAxisDeg, double azimuthDeg) {
    const double t = fromAxisDeg * 3.14159265358979323846 / 180, p = azimuthDeg * 3.14159265358979323846 / 180;
    return {std::sin(t) * std::cos(p), std::sin(t) * std::sin(p), std::cos(t)};
}

// Largest and rms of a sweep's errors.
struct ErrorStats {
    double maxAbs = 0, sumSq = 0;
    int count = 0;
    void add(double e) {
        maxAbs = std::max(maxAbs, std::abs(e));
        sumSq += e * e;
        ++count;
    }
    double rms() const { return count ? std::sqrt(sumSq / count) : 0.0; }
};

// Relative error where the truth is well above its noise, else the error relative to `floor`.
inline double relError(double model, double truth, double floor) {
    return (model - truth) / std::max(std::abs(truth), floor);
}

struct TwigGeometry {
    int needlesPerCone = 20;      // N
    double needleRadius = 0.0005; // r, metres
    double needleLength = 0.05;   // l, metres
    double coneAngle = 0.785398163397448; // φ, radians, needle to twig axis
    double coneSpacing = 0.0111;  // dh, metres along the axis between successive cones

    double twigRadius() const;    // R = l sin φ
    double coverage() const;      // A = 2Nr/(πR), seed §4.2 item 6
};

// Realistic pine twig of the brief: r = 0.5 mm, l = 5 cm, φ = 45°, N = 20, dh = 2πR/N.
TwigGeometry realisticPineTwig();
// A twig with the given cone coverage A and R/dh, keeping l, φ and N: r and dh follow.
TwigGeometry twigWithDensity(double coverageA, double radiusOverSpacing, int needlesPerCone = 20,
                             double coneAngle = 0.785398163397448);

// Band averages: opacity, and Phong diffuse (N·L) and specular ((N·H)^n) reflected light of
// unit coefficients under a unit light, self-shadowing by shadow rays included, averaged over
// the twig's screen band: 2R across (the needle tips' caps, up to R + r, are counted but the
// normalisation is 2R, so the band average times 2R is the exact total) and along the axis over
// the twig's true period 2·dh (successive cones are rotated by half a needle spacing, so one dh
// alone would see one parity of cones: up to ±40 % off the mean for N = 2..5).
struct TwigBandAverage {
    double opacity = 0;
    double diffuse = 0;
    double specular = 0;
    long raysCast = 0;      // primary + shadow, for the timing report
};

struct RayCastOptions {
    int samplesAcross = 96; // strata across the band (x)
    int samplesAlong = 24;  // strata along one period (t)
    std::uint64_t seed = 1;
    bool shadows = true;    // false: every visible point lit (for the tests of the caster)
    // Average over the twig's roll about its axis (uniform in one azimuthal period 2π/N):
    // a renderer's twigs have every roll, and the shader is roll-independent by construction.
    // At a fixed roll, needles whose plane contains V coincide on screen (e.g. side view,
    // N = 20, V along a needle's azimuth: −25 % opacity).
    bool averageRoll = true;
    // The renderer's stacking (forest/twig.hpp): cone k turned by frac(k·g) of the needle
    // spacing, g the golden-ratio conjugate, instead of the half spacing on odd cones. The
    // twig then has no period: the band is sampled over `goldenCones` cones.
    bool goldenStacking = false;
    int goldenCones = 32;
};

// V: unit, towards the eye; L: unit, towards the light; both in twig space (axis = +z).
// V must make at least ~2° with the axis (the band is then at most ~30 R long per period).
TwigBandAverage rayCastTwig(const TwigGeometry& twig, glm::dvec3 dirToEye, glm::dvec3 dirToLight,
                            double specularExponent, const RayCastOptions& options = {});

// The same, for one chord: the band average restricted to the strip of rays whose signed
// distance to the axis is x·R, x in [x0, x1] (the renderer's fragment case).
TwigBandAverage rayCastTwigStrip(const TwigGeometry& twig, glm::dvec3 dirToEye,
                                 glm::dvec3 dirToLight, double specularExponent, double x0,
                                 double x1, const RayCastOptions& options = {});

} // namespace conifer::twigtest
