// Explicit-needle twig ray caster: the reference the twig shader is measured against.
#include "twig/explicit_twig.hpp"
#include "support/capped_cylinder.hpp"

#include "core/rng.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <glm/geometric.hpp>

namespace conifer::twigtest {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kInf = std::numeric_limits<double>::infinity();

struct Needle {
    glm::dvec3 base;
    glm::dvec3 axis; // unit
};

struct Hit {
    double t = kInf;
    glm::dvec3 normal{0.0};
};

// Capped cylinder of radius r around base + s·axis, s in [0, l]. Returns the entry distance
// along o + t·d (t >= tMin) and the outward normal there; a ray starting inside returns t = tMin.
bool intersectNeedle(const Needle& needle, double r, double l, const glm::dvec3& o,
                     const glm::dvec3& d, double tMin, Hit& hit) {
    conifer::testing::CylinderInterval in;
    if (!conifer::testing::cappedCylinderInterval(needle.base, needle.axis, r, l, o, d, in)) return false;
    if (in.exit < tMin) return false;
    if (in.enter < tMin) { // origin inside the needle (shadow ray of a self-shadowed point)
        if (tMin < hit.t) {
            hit.t = tMin;
            hit.normal = -d;
        }
        return true;
    }
    if (in.enter >= hit.t) return true;
    hit.t = in.enter;
    hit.normal = in.normalAtEnter;
    return true;
}

class ExplicitTwig {
public:
    ExplicitTwig(const TwigGeometry& g, int coneMin, int coneMax, bool golden)
        : g_(g), coneMin_(coneMin), coneMax_(coneMax) {
        const int n = g.needlesPerCone;
        const double cphi = std::cos(g.coneAngle), sphi = std::sin(g.coneAngle);
        needles_.reserve(static_cast<size_t>((coneMax - coneMin + 1) * n));
        for (int k = coneMin; k <= coneMax; ++k) {
            // Half-spacing rotation per cone, or forest/twig.hpp's golden-ratio turn.
            const double offset = golden ? 2 * kPi * std::fmod(k * 0.6180339887498949, 1.0) / n
                                         : ((k & 1) ? kPi / n : 0.0);
            for (int j = 0; j < n; ++j) {
                const double theta = 2 * kPi * j / n + offset;
                needles_.push_back({glm::dvec3(0, 0, k * g.coneSpacing),
                                    glm::dvec3(sphi * std::cos(theta), sphi * std::sin(theta), cphi)});
            }
        }
        const double zA = g.needleLength * cphi;
        needleZMin_ = std::min(0.0, zA) - g.needleRadius;
        needleZMax_ = std::max(0.0, zA) + g.needleRadius;
        boundRadius_ = g.twigRadius() + 2 * g.needleRadius;
    }

    // Closest hit along o + t·d, t in [tMin, tMax]; anyHit stops at the first one found.
    bool trace(const glm::dvec3& o, const glm::dvec3& d, double tMin, bool anyHit, Hit& hit) const {
        // Parameter interval inside the bounding cylinder, then the cones it can reach.
        double t0, t1;
        if (!conifer::testing::infiniteCylinderInterval({o.x, o.y, 0.0}, {d.x, d.y, 0.0}, boundRadius_, t0, t1))
            return false;
        t0 = std::max(t0, tMin);
        if (t0 > t1) return false;
        double zLo = -kInf, zHi = kInf;
        if (std::isfinite(t0) && std::isfinite(t1)) {
            zLo = std::min(o.z + t0 * d.z, o.z + t1 * d.z);
            zHi = std::max(o.z + t0 * d.z, o.z + t1 * d.z);
        } else if (std::abs(d.z) < 1e-300) {
            zLo = zHi = o.z;
        }
        const double dh = g_.coneSpacing;
        const double kLoD = std::ceil((zLo - needleZMax_) / dh);
        const double kHiD = std::floor((zHi - needleZMin_) / dh);
        const int kLo = static_cast<int>(std::max<double>(coneMin_, kLoD));
        const int kHi = static_cast<int>(std::min<double>(coneMax_, kHiD));
        const int n = g_.needlesPerCone;
        bool any = false;
        // Cones in the ray's order: once a cone's slab of needles starts beyond the closest hit,
        // no further cone can be closer (near the axis a ray crosses hundreds of cones).
        const bool down = d.z < 0;
        for (int step = 0; step <= kHi - kLo; ++step) {
            const int k = down ? kHi - step : kLo + step;
            if (std::abs(d.z) > 1e-9 && std::isfinite(hit.t)) {
                const double slabEnter =
                    down ? (k * dh + needleZMax_ - o.z) / d.z : (k * dh + needleZMin_ - o.z) / d.z;
                if (slabEnter > hit.t) break;
            }
            const Needle* cone = &needles_[static_cast<size_t>((k - coneMin_) * n)];
            for (int j = 0; j < n; ++j) {
                if (intersectNeedle(cone[j], g_.needleRadius, g_.needleLength, o, d, tMin, hit)) {
                    any = true;
                    if (anyHit) return true;
                }
            }
        }
        return any;
    }

private:
    TwigGeometry g_;
    int coneMin_, coneMax_;
    std::vector<Needle> needles_;
    double needleZMin_ = 0, needleZMax_ = 0, boundRadius_ = 0;
};

} // namespace

double TwigGeometry::twigRadius() const { return needleLength * std::sin(coneAngle); }
double TwigGeometry::coverage() const {
    return 2.0 * needlesPerCone * needleRadius / (kPi * twigRadius());
}

TwigGeometry realisticPineTwig() {
    TwigGeometry g;
    g.coneSpacing = 2 * kPi * g.twigRadius() / g.needlesPerCone;
    return g;
}

TwigGeometry twigWithDensity(double coverageA, double radiusOverSpacing, int needlesPerCone,
                             double coneAngle) {
    TwigGeometry g;
    g.needlesPerCone = needlesPerCone;
    g.coneAngle = coneAngle;
    const double radius = g.twigRadius();
    g.needleRadius = coverageA * kPi * radius / (2.0 * needlesPerCone);
    g.coneSpacing = radius / radiusOverSpacing;
    return g;
}

TwigBandAverage rayCastTwigStrip(const TwigGeometry& g, glm::dvec3 V0, glm::dvec3 L0,
                                 double specularExponent, double x0, double x1,
                                 const RayCastOptions& options) {
    V0 = glm::normalize(V0);
    L0 = glm::normalize(L0);
    const glm::dvec3& V = V0;
    const glm::dvec3& L = L0;
    const glm::dvec3 z(0, 0, 1);
    const double R = g.twigRadius();
    const double boundR = R + 2 * g.needleRadius;
    const double sv = std::max(std::sqrt(V.x * V.x + V.y * V.y), 1e-9);
    const double sl = std::max(std::sqrt(L.x * L.x + L.y * L.y), 1e-9);
    // Enough cones that every primary ray of the middle period and every shadow ray stays
    // inside the twig: axial reach of a chord is 2·boundR·|cot|, plus a needle's own length.
    const double reach = boundR * (std::abs(V.z) / sv + 2 * std::abs(L.z) / sl) +
                         2 * g.needleLength + 2 * g.coneSpacing;
    const int margin = static_cast<int>(std::min(20000.0, std::ceil(reach / g.coneSpacing))) + 2;
    const int sampledCones = options.goldenStacking ? std::max(options.goldenCones, 1) : 2;
    ExplicitTwig twig(g, -margin, margin + sampledCones, options.goldenStacking);

    Rng rng(options.seed);
    TwigBandAverage sum;
    const int nx = options.samplesAcross, nt = options.samplesAlong;
    const double rollPeriod = 2 * kPi / g.needlesPerCone;
    for (int i = 0; i < nx; ++i) {
        for (int j = 0; j < nt; ++j) {
            // Roll: the twig turned about its axis (equivalently V and L turned by −roll).
            const double roll = options.averageRoll ? rollPeriod * rng.uniform() : 0.0;
            const double cr = std::cos(roll), sr = std::sin(roll);
            const glm::dvec3 V(cr * V0.x - sr * V0.y, sr * V0.x + cr * V0.y, V0.z);
            const glm::dvec3 L(cr * L0.x - sr * L0.y, sr * L0.x + cr * L0.y, L0.z);
            // Screen band frame: e_V = projection of V on the cross-section, e_U = z × e_V.
            glm::dvec3 eV(V.x, V.y, 0);
            eV = glm::length(eV) > 1e-12 ? glm::normalize(eV) : glm::dvec3(cr, sr, 0);
            const glm::dvec3 eU = glm::cross(z, eV);
            const glm::dvec3 H = glm::length(V + L) > 1e-12 ? glm::normalize(V + L) : glm::dvec3(0.0);
            const double x = (x0 + (x1 - x0) * (i + rng.uniform()) / nx) * R;
            // Successive cones are rotated by half a needle spacing: the twig repeats every
            // 2·dh, so the average over "one stacking period" samples two cones.
            const double t = sampledCones * g.coneSpacing * (j + rng.uniform()) / nt;
            const glm::dvec3 p = x * eU + t * z;
            Hit hit;
            ++sum.raysCast;
            // The primary ray comes from the eye: direction -V, first hit = largest t along +V,
            // so trace from p along +V from -inf... equivalently along -V from far out.
            const glm::dvec3 origin = p + V * (4 * boundR / sv + 4 * g.needleLength);
            if (!twig.trace(origin, -V, 0.0, false, hit)) continue;
            sum.opacity += 1;
            const glm::dvec3 hitPoint = origin - V * hit.t;
            const double nl = glm::dot(hit.normal, L);
            if (nl <= 0) continue; // the needle shadows itself
            bool lit = true;
            if (options.shadows) {
                Hit shadow;
                ++sum.raysCast;
                const glm::dvec3 so = hitPoint + hit.normal * (1e-6 * g.needleRadius);
                lit = !twig.trace(so, L, 0.0, true, shadow);
            }
            if (!lit) continue;
            sum.diffuse += nl;
            const double nh = glm::dot(hit.normal, H);
            if (nh > 0) sum.specular += std::pow(nh, specularExponent);
        }
    }
    const double count = static_cast<double>(nx) * nt;
    sum.opacity /= count;
    sum.diffuse /= count;
    sum.specular /= count;
    return sum;
}

TwigBandAverage rayCastTwig(const TwigGeometry& g, glm::dvec3 V, glm::dvec3 L,
                            double specularExponent, const RayCastOptions& options) {
    // Sample the band out to the caps of the needle tips, normalise to 2R.
    const double edge = 1.0 + 2 * g.needleRadius / g.twigRadius();
    TwigBandAverage a = rayCastTwigStrip(g, V, L, specularExponent, -edge, edge, options);
    a.opacity *= edge;
    a.diffuse *= edge;
    a.specular *= edge;
    return a;
}

} // namespace conifer::twigtest
