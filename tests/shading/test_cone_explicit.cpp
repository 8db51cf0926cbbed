// The needle-cone shader (level 2, glsl/lib/cone.glsl) against a cone of explicit needles:
// N real capped cylinders of radius r and length l leaving the apex at angle phi to the cone
// axis, at azimuths 2 pi i / N + roll, ray cast orthographically along -V over a fine jittered
// grid covering the cone's projection. Measured: the summed projected area of the front and
// back halves (the linear part, seed Eq 10 times N r l / (pi S_pix)), the coverage (fraction
// of rays hitting any needle, the union), and the Phong diffuse (N.L)+ and specular (N.H)^n of
// the first hit with the exact cylinder (or cap) normal, no shadowing between needles (the cone
// shader has none). Compared with the GLSL halves composited by needleConeComposite.
// Figures printed here are the ones in docs/accuracy.md.
#include "core/rng.hpp"
#include "gpu_fixture.hpp"
#include "support/capped_cylinder.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <limits>
#include <vector>

#include <glm/glm.hpp>

using namespace conifer;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kInf = std::numeric_limits<double>::infinity();
using Vec = glm::dvec3;

struct ConeGeometry {
    int needles;     // N
    double radius;   // r
    double length;   // l
    double phi;      // needle to cone axis, radians
};

// Capped cylinder around s * axis, s in [0, l] (apex at the origin). Entry distance along
// o + t d and the outward normal there; `cap` tells whether the entry is through an end cap.
bool intersectNeedle(const Vec& axis, double r, double l, const Vec& o, const Vec& d, double& tHit,
                     Vec& normal, bool& cap) {
    conifer::testing::CylinderInterval hit;
    if (!conifer::testing::cappedCylinderInterval(Vec(0), axis, r, l, o, d, hit)) return false;
    tHit = hit.enter;
    cap = hit.enterThroughCap;
    normal = hit.normalAtEnter;
    return true;
}

// Image-plane frame for the view V: e2 normal to the axis z and V, t = V x e2.
void viewFrame(const Vec& V, Vec& e2, Vec& t) {
    const Vec w = glm::cross(Vec(0, 0, 1), V);
    e2 = glm::length(w) > 1e-9 ? glm::normalize(w) : Vec(0, 1, 0);
    t = glm::normalize(glm::cross(V, e2));
}

// The area S_c of the cone's silhouette seen along V: the convex hull of the projected apex
// and rim (the rim sampled at 2048 azimuths), grown by the needle radius r with Steiner's
// formula for a convex set, area + perimeter r + pi r^2 (the capped cylinders lie within
// r of their axes). The tightest pixel footprint that holds the whole cone.
double coneSilhouetteArea(const ConeGeometry& g, const Vec& V) {
    Vec e2, t;
    viewFrame(V, e2, t);
    std::vector<glm::dvec2> p{{0.0, 0.0}};
    for (int i = 0; i < 2048; ++i) {
        const double th = 2 * kPi * i / 2048;
        const Vec tip = g.length * Vec(std::sin(g.phi) * std::cos(th), std::sin(g.phi) * std::sin(th), std::cos(g.phi));
        p.push_back({glm::dot(tip, e2), glm::dot(tip, t)});
    }
    std::sort(p.begin(), p.end(), [](const glm::dvec2& a, const glm::dvec2& b) { return a.x < b.x || (a.x == b.x && a.y < b.y); });
    auto turn = [](const glm::dvec2& o, const glm::dvec2& a, const glm::dvec2& b) {
        return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
    };
    std::vector<glm::dvec2> hull(2 * p.size());
    size_t k = 0;
    for (size_t i = 0; i < p.size(); ++i) { // monotone chain: lower hull
        while (k >= 2 && turn(hull[k - 2], hull[k - 1], p[i]) <= 0) --k;
        hull[k++] = p[i];
    }
    for (size_t i = p.size() - 1, lower = k + 1; i-- > 0;) { // upper hull
        while (k >= lower && turn(hull[k - 2], hull[k - 1], p[i]) <= 0) --k;
        hull[k++] = p[i];
    }
    hull.resize(k - 1);
    double area = 0, perimeter = 0;
    for (size_t i = 0; i < hull.size(); ++i) {
        const glm::dvec2& a = hull[i];
        const glm::dvec2& b = hull[(i + 1) % hull.size()];
        area += 0.5 * (a.x * b.y - a.y * b.x);
        perimeter += glm::length(b - a);
    }
    return std::abs(area) + perimeter * g.radius + kPi * g.radius * g.radius;
}

struct ExplicitCone {
    double lateralFront = 0, lateralBack = 0; // summed projected area of the lateral surfaces
    double caps = 0;                          // summed projected area of the end caps
    double covered = 0;                       // area hit by any needle (the union)
    double diffuse = 0, specular = 0;         // integral over the image of the first hit's Phong terms
    double diffuseNoCaps = 0, specularNoCaps = 0; // the same, cap hits not shaded (as the shader)
};

// Rays along -V through a `grid` x `grid` jittered grid over the cone's bounding box, for
// `rolls` rolls of the cone about its axis (uniform in one azimuthal period 2 pi / N: the
// shader is roll-independent; at one roll, needles whose plane contains V coincide).
ExplicitCone rayCastCone(const ConeGeometry& g, const Vec& V, const Vec& L, double n, int grid,
                         int rolls, uint64_t seed) {
    Vec e2, t;
    viewFrame(V, e2, t);
    const Vec H = glm::normalize(V + L);
    // theta_V: azimuth of V's projection (the shader's front half is within pi/2 of it).
    const double thetaV = std::atan2(V.y, V.x);
    const bool alongAxis = std::hypot(V.x, V.y) < 1e-9;
    ExplicitCone out;
    Rng rng(seed);
    for (int roll = 0; roll < rolls; ++roll) {
        const double rollAngle = (roll + 0.5) / rolls * 2 * kPi / g.needles;
        std::vector<Vec> axes;
        std::vector<bool> front;
        double u0 = 0, u1 = 0, w0 = 0, w1 = 0; // bounding box of the needles' projections
        for (int i = 0; i < g.needles; ++i) {
            const double th = 2 * kPi * i / g.needles + rollAngle;
            const Vec a(std::sin(g.phi) * std::cos(th), std::sin(g.phi) * std::sin(th), std::cos(g.phi));
            axes.push_back(a);
            front.push_back(alongAxis ? std::cos(th) >= 0 : std::cos(th - thetaV) >= 0);
            const Vec tip = g.length * a;
            u0 = std::min(u0, glm::dot(tip, e2));
            u1 = std::max(u1, glm::dot(tip, e2));
            w0 = std::min(w0, glm::dot(tip, t));
            w1 = std::max(w1, glm::dot(tip, t));
        }
        const double pad = 1.5 * g.radius;
        u0 -= pad, u1 += pad, w0 -= pad, w1 += pad;
        const double du = (u1 - u0) / grid, dw = (w1 - w0) / grid, cell = du * dw / rolls;
        const Vec d = -V;
        for (int iu = 0; iu < grid; ++iu)
            for (int iw = 0; iw < grid; ++iw) {
                const double u = u0 + (iu + rng.uniform()) * du, w = w0 + (iw + rng.uniform()) * dw;
                const Vec o = u * e2 + w * t + 4 * g.length * V;
                double best = kInf;
                Vec bestNormal(0);
                bool bestCap = false;
                for (int i = 0; i < g.needles; ++i) {
                    double th;
                    Vec nrm;
                    bool cap;
                    if (!intersectNeedle(axes[static_cast<size_t>(i)], g.radius, g.length, o, d, th, nrm, cap)) continue;
                    if (cap) out.caps += cell;
                    else (front[static_cast<size_t>(i)] ? out.lateralFront : out.lateralBack) += cell;
                    if (th < best) best = th, bestNormal = nrm, bestCap = cap;
                }
                if (best == kInf) continue;
                out.covered += cell;
                const double nl = std::max(glm::dot(bestNormal, L), 0.0);
                const double nh = glm::dot(bestNormal, H);
                const double spec = nh > 0 ? std::pow(nh, n) : 0.0;
                out.diffuse += cell * nl;
                out.specular += cell * spec;
                if (!bestCap) out.diffuseNoCaps += cell * nl, out.specularNoCaps += cell * spec;
            }
    }
    return out;
}

struct Config {
    ConeGeometry g;
    double phiV;     // view angle to the cone axis
    Vec V, L;
    double n;
    const char* view;
};

Vec fromAngles(double polar, double azimuth) {
    return {std::sin(polar) * std::cos(azimuth), std::sin(polar) * std::sin(azimuth), std::cos(polar)};
}

glm::vec4 v4(const Vec& v, double w) { return {float(v.x), float(v.y), float(v.z), float(w)}; }

struct Stats {
    double maxErr = 0, sumErr = 0, worstSigned = 0;
    long count = 0;
    void add(double e) {
        if (std::abs(e) > maxErr) maxErr = std::abs(e), worstSigned = e;
        sumErr += std::abs(e);
        ++count;
    }
    double mean() const { return count ? sumErr / count : 0; }
};

} // namespace

// The sweep: views along the axis, 30 deg, grazing the cone's surface (phi_V = phi), the side
// (90 deg), from behind (150, 180 deg); phi 10..80 deg; N 8, 20, 40; r/l 0.005, 0.02; light
// at the eye (L = V) or oblique; n = 20. Pixel footprints S_pix = the cone's silhouette area
// S_c (the tightest pixel that holds the cone) and 4 S_c.
TEST(ConeExplicitGl, CompositeAgainstRayCastNeedles) {
    std::vector<Config> configs;
    const double deg = kPi / 180;
    for (double phiDeg : {10.0, 30.0, 45.0, 60.0, 80.0})
        for (int N : {8, 20, 40})
            for (double rOverL : {0.005, 0.02}) {
                const ConeGeometry g{N, rOverL, 1.0, phiDeg * deg};
                const std::pair<double, const char*> views[] = {{0.0, "axis"},      {30 * deg, "30deg"},
                                                                {phiDeg * deg, "grazing"}, {90 * deg, "side"},
                                                                {150 * deg, "150deg"}, {180 * deg, "behind"}};
                for (const auto& [phiV, name] : views) {
                    const Vec V = fromAngles(phiV, 0.3);
                    for (int light = 0; light < 2; ++light) {
                        const Vec L = light == 0 ? V : glm::normalize(Vec(0.5, -0.6, 0.62));
                        configs.push_back({g, phiV, V, L, 20.0, name});
                    }
                }
            }
    // The shader side: both halves and the composite, for S_pix = S_c and 4 S_c.
    const double pixelFactors[2] = {1.0, 4.0};
    std::vector<glm::vec4> in0, in1, in2;
    for (const Config& c : configs)
        for (double k : pixelFactors) {
            const double S = k * coneSilhouetteArea(c.g, c.V);
            const double scale = c.g.needles * c.g.radius * c.g.length / (kPi * S);
            in0.push_back(v4(c.L, c.n));
            in1.push_back(v4(c.V, c.g.phi));
            in2.push_back(v4(Vec(0, 0, 1), scale));
        }
    gl::GpuEvaluator eval{*shading_test::Gpu::get().shaders, "probe/cone.frag", 3, 4};
    eval.setUniform("uConeNodes", 0);
    const auto out = eval.evaluate({in0, in1, in2});

    Stats linear, capsShare, overlap, coverage[2], coverageProposed[2], diffuse[2],
        specular[2], diffuseProposed[2], specularProposed[2];
    double worstOverlap = 0;
    const Config* worstOverlapConfig = nullptr;
    for (size_t ci = 0; ci < configs.size(); ++ci) {
        const Config& c = configs[ci];
        const ExplicitCone truth = rayCastCone(c.g, c.V, c.L, c.n, 320, 4, 1000 + ci);
        const double Sc = coneSilhouetteArea(c.g, c.V);
        const double lateral = truth.lateralFront + truth.lateralBack;
        const double summed = lateral + truth.caps;
        // (1) Linear part: the halves' needle area N r l / pi * int s_v d theta (Eq 10) against
        // the ray-cast summed lateral areas, each half (whole cone along the axis, where the
        // shader's split is arbitrary).
        const glm::vec4 f = out[0][2 * ci], b = out[1][2 * ci];
        const double areaPerUnit = c.g.needles * c.g.radius * c.g.length / kPi;
        if (c.phiV == 0.0 || c.phiV == kPi) {
            linear.add((areaPerUnit * (f.z + b.z) - lateral) / lateral);
        } else {
            linear.add((areaPerUnit * f.z - truth.lateralFront) / truth.lateralFront);
            linear.add((areaPerUnit * b.z - truth.lateralBack) / truth.lateralBack);
        }
        capsShare.add(truth.caps / summed);
        const double ov = 1 - truth.covered / summed;
        overlap.add(ov);
        if (ov > worstOverlap) worstOverlap = ov, worstOverlapConfig = &c;
        for (int k = 0; k < 2; ++k) {
            const double S = pixelFactors[k] * Sc;
            const glm::vec4 comp = out[3][2 * ci + static_cast<size_t>(k)];
            const double trueCoverage = truth.covered / S;
            // (2) needleConeComposite as it is: coverage, diffuse and specular pixel fractions.
            coverage[k].add((comp.z - trueCoverage) / trueCoverage);
            const double lightFloor = 0.02 * trueCoverage; // 2 % of the coverage
            diffuse[k].add((comp.x - truth.diffuse / S) / std::max(truth.diffuse / S, lightFloor));
            if (std::getenv("CONE_DEBUG") && k == 0)
                std::printf("phi %4.0f N %2d r/l %.3f view %-7s L%d | cov true %.4f comp %.4f | dif true %.4f (nocap %.4f) comp %.4f lin %.4f | spe true %.4f comp %.4f lin %.4f\n",
                            c.g.phi * 180 / kPi, c.g.needles, c.g.radius, c.view, int(ci % 2), trueCoverage, comp.z,
                            truth.diffuse / S, truth.diffuseNoCaps / S, comp.x, areaPerUnit * (f.x + b.x) / S,
                            truth.specular / S, comp.y, areaPerUnit * (f.y + b.y) / S);
            specular[k].add((comp.y - truth.specular / S) / std::max(truth.specular / S, lightFloor));
            // (3) Proposed: overlap taken within the cone's own silhouette S_c (the needles'
            // density on screen), not within the pixel: coverage = S_c/S (1 - (1-a_f)(1-a_b)),
            // a = needle area / S_c, caps added to each half's area; radiance X_f + (1-a_f) X_b.
            const double capsHalf = 0.5 * truth.caps; // measured; closed form in docs/accuracy.md
            const double aF = std::min(1.0, (areaPerUnit * f.z + capsHalf) / Sc);
            const double aB = std::min(1.0, (areaPerUnit * b.z + capsHalf) / Sc);
            const double propCoverage = Sc / S * (1 - (1 - aF) * (1 - aB));
            coverageProposed[k].add((propCoverage - trueCoverage) / trueCoverage);
            const double propDiffuse = areaPerUnit * (f.x + (1 - aF) * b.x) / S;
            const double propSpecular = areaPerUnit * (f.y + (1 - aF) * b.y) / S;
            diffuseProposed[k].add((propDiffuse - truth.diffuseNoCaps / S) / std::max(truth.diffuseNoCaps / S, lightFloor));
            specularProposed[k].add((propSpecular - truth.specularNoCaps / S) / std::max(truth.specularNoCaps / S, lightFloor));
        }
    }
    std::printf("explicit cone, %zu configurations (phi 10-80 deg, N 8-40, r/l 0.005-0.02, 6 views, 2 lights, n = 20)\n",
                configs.size());
    std::printf("  halves' needle area (Eq 10 x N r l/pi) vs ray-cast lateral area: max %.3g mean %.3g\n", linear.maxErr, linear.mean());
    std::printf("  end caps' share of the summed area: max %.3g mean %.3g\n", capsShare.maxErr, capsShare.mean());
    std::printf("  overlap 1 - union/sum: max %.3g mean %.3g (worst: phi %.0f deg N %d r/l %.3g view %s)\n", overlap.maxErr,
                overlap.mean(), worstOverlapConfig->g.phi * 180 / kPi, worstOverlapConfig->g.needles,
                worstOverlapConfig->g.radius, worstOverlapConfig->view);
    for (int k = 0; k < 2; ++k) {
        std::printf("  S_pix = %.0f S_c: needleConeComposite coverage max %.3g (signed %.3g) mean %.3g | diffuse max %.3g mean %.3g | specular max %.3g mean %.3g\n",
                    pixelFactors[k], coverage[k].maxErr, coverage[k].worstSigned, coverage[k].mean(), diffuse[k].maxErr,
                    diffuse[k].mean(), specular[k].maxErr, specular[k].mean());
        std::printf("  S_pix = %.0f S_c: proposed (overlap within S_c, caps) coverage max %.3g (signed %.3g) mean %.3g | diffuse max %.3g mean %.3g | specular max %.3g mean %.3g\n",
                    pixelFactors[k], coverageProposed[k].maxErr, coverageProposed[k].worstSigned, coverageProposed[k].mean(),
                    diffuseProposed[k].maxErr, diffuseProposed[k].mean(), specularProposed[k].maxErr, specularProposed[k].mean());
    }
    // The linear part must hold to the sampling noise: this checks the normalisation
    // N r l/(pi S_pix) of Eq 6/8/10 and the front/back split.
    EXPECT_LT(linear.maxErr, 0.02);
    // Measured bounds of the composite as it is (llvmpipe: coverage max +52 %, mean 6.2 % at
    // S_pix = S_c), kept as regression limits: the front/back overlap of the real needles is
    // not that of independent needles (docs/accuracy.md).
    EXPECT_LT(coverage[0].maxErr, 0.6);
    EXPECT_LT(coverage[0].mean(), 0.08);
    // needleConeComposite takes the overlap within the pixel, so it vanishes as S_pix grows
    // while the needles' own overlap does not: at 4 S_c the proposed form (overlap within the
    // silhouette) must be at least twice as close on average.
    EXPECT_LT(2 * coverageProposed[1].mean(), coverage[1].mean());
    EXPECT_GT(overlap.maxErr, 0.3); // the caster does see overlapping needles
}
