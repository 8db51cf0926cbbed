// The needle and needle-cone shaders (glsl/lib/needle.glsl, cone.glsl), run on the GL
// context through their probes, against double-precision quadrature of the seed's defining
// integrals (reference.hpp). Figures printed here are the ones in docs/shading.md.
#include "core/rng.hpp"
#include "gpu_fixture.hpp"
#include "reference.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cstdlib>
#include <cmath>
#include <cstdio>

using namespace conifer;
using shading_ref::Vec;
using shading_ref::kPi;

namespace {

Vec randomUnit(Rng& rng) {
    for (;;) {
        Vec v(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
        const double l = glm::length(v);
        if (l > 1e-3 && l <= 1) return v / l;
    }
}

// Rounds to float and renormalises in float, so the reference sees exactly the GPU's input.
Vec toFloatUnit(const Vec& v) {
    // The reference takes the very float vectors the shader gets (unit to ~6e-8): near L = -V
    // the half vector depends on the last bits of V + L, so a renormalised copy would differ.
    glm::vec3 f = glm::normalize(glm::vec3(v));
    return Vec(f);
}

Vec tilt(Rng& rng, const Vec& v, double angle) {
    Vec p = glm::normalize(glm::cross(v, randomUnit(rng)));
    return glm::normalize(std::cos(angle) * v + std::sin(angle) * p);
}

// Adversarial and random (L, V, axis) triples: V or L along the axis (and nearly), L = +-V
// (and nearly), grazing V (normal to the axis), random.
struct Triple {
    Vec L, V, a;
};
Triple makeTriple(Rng& rng, int i) {
    Vec a = randomUnit(rng), V = randomUnit(rng), L = randomUnit(rng);
    const double tiny = std::pow(10.0, -rng.uniform(1, 7));
    switch (i % 10) {
    case 0: V = a; break;
    case 1: V = tilt(rng, a, tiny); break;
    case 2: L = V; break;
    case 3: L = -tilt(rng, V, tiny); break;
    case 4: L = tilt(rng, a, tiny); break;
    case 5: V = tilt(rng, glm::normalize(glm::cross(a, randomUnit(rng))), tiny); break;
    case 6: L = tilt(rng, V, tiny); break;
    default: break;
    }
    return {toFloatUnit(L), toFloatUnit(V), toFloatUnit(a)};
}

glm::vec4 v4(const Vec& v, double w) { return {float(v.x), float(v.y), float(v.z), float(w)}; }

double logUniform(Rng& rng, double lo, double hi) {
    return std::exp(rng.uniform(std::log(lo), std::log(hi)));
}

// W(n) = int cos^(n+1) over [-pi/2, pi/2] (the brightest needle highlight is W/2).
double lobeWidth(double n) { return std::sqrt(kPi) * std::exp(std::lgamma(0.5 * n + 1) - std::lgamma(0.5 * n + 1.5)); }

struct ErrorStats {
    double maxErr = 0, sumErr = 0;
    long count = 0;
    void add(double e) { maxErr = std::max(maxErr, e); sumErr += e; ++count; }
    double mean() const { return count ? sumErr / count : 0; }
};

} // namespace

TEST(ShadingCpu, Eq2WithUnsignedAngleMatchesSurfaceIntegral) {
    Rng rng(11);
    double worst = 0;
    for (int i = 0; i < 2000; ++i) {
        const Triple t = makeTriple(rng, i);
        const double ref = shading_ref::needleDiffuseWeighted(t.L, t.V, t.a);
        const double closed = shading_ref::reducedDiffuseWeighted(t.L, t.V, t.a);
        worst = std::max(worst, std::abs(closed - ref));
    }
    std::printf("Eq 2 (double) vs surface quadrature: max abs error %.3g\n", worst);
    EXPECT_LT(worst, 1e-6); // inputs are unit only to float precision
}

TEST(ShadingCpu, ReducedSpecularMatchesSurfaceIntegral) {
    Rng rng(12);
    double worst = 0;
    for (int i = 0; i < 600; ++i) {
        const Triple t = makeTriple(rng, i);
        const double n = logUniform(rng, 1, 1e4);
        const double ref = shading_ref::needleSpecularWeighted(t.L, t.V, t.a, n);
        const double red = shading_ref::reducedSpecularWeighted(t.L, t.V, t.a, n);
        worst = std::max(worst, std::abs(red - ref) / std::max(ref, 1e-9 * lobeWidth(n)));
    }
    std::printf("reduced G(d) form vs surface quadrature: max rel error %.3g\n", worst);
    EXPECT_LT(worst, 1e-6);
}

namespace {
struct NeedleSamples {
    std::vector<Triple> t;
    std::vector<double> n, r, l, pix;
    std::vector<std::vector<glm::vec4>> out;
};
NeedleSamples runNeedle(int count, uint64_t seed) {
    Rng rng(seed);
    NeedleSamples s;
    std::vector<glm::vec4> in0, in1, in2, in3;
    for (int i = 0; i < count; ++i) {
        s.t.push_back(makeTriple(rng, i));
        const double n = (i % 7 == 0) ? ((i / 7) % 2 ? 1.0 : 1e4) : logUniform(rng, 1, 1e4);
        s.n.push_back(float(n));
        s.r.push_back(float(logUniform(rng, 1e-4, 1e-2)));
        s.l.push_back(float(logUniform(rng, 1e-2, 1)));
        s.pix.push_back(float(logUniform(rng, 1e-7, 1e-1)));
        in0.push_back(v4(s.t.back().L, s.n.back()));
        in1.push_back(v4(s.t.back().V, s.r.back()));
        in2.push_back(v4(s.t.back().a, s.l.back()));
        in3.push_back({float(s.pix.back()), 0, 0, 0});
    }
    gl::GpuEvaluator eval{*shading_test::Gpu::get().shaders, "probe/needle.frag", 4, 2};
    s.out = eval.evaluate({in0, in1, in2, in3});
    return s;
}
} // namespace

TEST(NeedleGl, DiffuseMatchesSurfaceQuadrature) {
    const NeedleSamples s = runNeedle(12000, 21);
    ErrorStats weighted, plain;
    for (size_t i = 0; i < s.t.size(); ++i) {
        const Triple& t = s.t[i];
        const double refW = shading_ref::needleDiffuseWeighted(t.L, t.V, t.a);
        const double sV = shading_ref::sv(t.V, t.a);
        // Absolute floor 2e-6: float rounding of P, Q (|P|, |Q| <= 1) times pi/4.
        const double eW = std::abs(s.out[0][i].y - refW) / std::max(refW, 2e-2);
        weighted.add(eW);
        EXPECT_LT(eW, 1e-4) << i;
        if (sV > 1e-3) {
            const double ref = refW / sV;
            const double e = std::abs(s.out[0][i].x - ref) / std::max(ref, 2e-2);
            plain.add(e);
            EXPECT_LT(e, 1e-4) << i;
        }
    }
    std::printf("needleDiffuseWeighted: max %.3g mean %.3g (rel, floor 0.02); needleDiffuse: max %.3g mean %.3g\n",
                weighted.maxErr, weighted.mean(), plain.maxErr, plain.mean());
}

TEST(NeedleGl, SpecularMatchesSurfaceQuadrature) {
    const NeedleSamples s = runNeedle(12000, 22);
    ErrorStats ours, seed;
    for (size_t i = 0; i < s.t.size(); ++i) {
        const Triple& t = s.t[i];
        const double n = s.n[i];
        const double refW = shading_ref::needleSpecularWeighted(t.L, t.V, t.a, n);
        const double sV = shading_ref::sv(t.V, t.a);
        // Floor 1e-3 of the brightest highlight this n can give (W/2, at s_h = 1, d = 0), i.e.
        // an absolute 1e-7 W/2: with V nearly along the axis, cross(axis, V) in float has an
        // absolute error of ~1e-7, so d is known to 1e-7 / s_v and s_v R_s to ~1e-7 W/2.
        const double floor = 1e-3 * 0.5 * lobeWidth(n);
        const double eW = std::abs(s.out[0][i].w - refW) / std::max(refW, floor);
        ours.add(eW);
        EXPECT_LT(eW, 1e-4) << i << " n=" << n << " gpu " << s.out[0][i].w << " ref " << refW;
        if (sV > 1e-2) {
            const double ref = refW / sV;
            seed.add(std::abs(s.out[1][i].z - ref) / std::max(ref, 0.01 * 0.5 * lobeWidth(n)));
        }
    }
    std::printf("needleSpecularWeighted: max %.3g mean %.3g (rel, floor 1e-3 W/2); seed Eq 4: max %.3g mean %.3g (rel, floor 1%% W/2)\n",
                ours.maxErr, ours.mean(), seed.maxErr, seed.mean());
    EXPECT_GT(seed.maxErr, 100 * ours.maxErr);
}

TEST(NeedleGl, ProjectedAreaAndOpacityMatchQuadrature) {
    const NeedleSamples s = runNeedle(12000, 23);
    double worst = 0;
    for (size_t i = 0; i < s.t.size(); ++i) {
        const Triple& t = s.t[i];
        // Projected area = int (N.V)+ dS over the lateral surface and both caps.
        const shading_ref::NeedleFrame f = shading_ref::frameFor(t.a);
        std::vector<double> br;
        shading_ref::addTerminators(f, t.V, br);
        const double lateral = s.r[i] * s.l[i] * shading_ref::integrate(
            [&](double a) { return std::max(glm::dot(shading_ref::normalAt(f, a), t.V), 0.0); }, 0, 2 * kPi, br);
        const double caps = kPi * s.r[i] * s.r[i] * std::abs(glm::dot(t.a, t.V));
        const double ref = lateral + caps;
        const double e = std::abs(s.out[1][i].x - ref) / ref;
        worst = std::max(worst, e);
        EXPECT_LT(e, 1e-4) << i; // s_v from a float cross product: ~1e-7 absolute
        const double op = std::min(1.0, ref / s.pix[i]);
        EXPECT_NEAR(s.out[1][i].y, op, 1e-4 * std::max(op, 1e-2)) << i;
    }
    std::printf("needleProjectedArea: max rel error %.3g\n", worst);
}

TEST(NeedleGl, StressMillionInputsFiniteAndBounded) {
    const NeedleSamples s = runNeedle(1 << 20, 24);
    long bad = 0;
    for (size_t i = 0; i < s.t.size(); ++i) {
        const glm::vec4 a = s.out[0][i], b = s.out[1][i];
        const bool ok = std::isfinite(a.x) && std::isfinite(a.y) && std::isfinite(a.z) &&
                        std::isfinite(a.w) && std::isfinite(b.x) && std::isfinite(b.y) &&
                        a.x >= 0 && a.x <= kPi / 4 + 1e-6 && a.y >= 0 && a.y <= kPi / 4 + 1e-6 &&
                        a.z >= 0 && a.z <= 1 && a.w >= 0 && a.w <= 1 && b.x >= 0 && b.y >= 0 &&
                        b.y <= 1;
        if (!ok && bad++ < 5) ADD_FAILURE() << i << ": " << a.x << " " << a.y << " " << a.z << " " << a.w << " " << b.x << " " << b.y;
    }
    EXPECT_EQ(bad, 0);
}

namespace {
struct ConeSamples {
    std::vector<Triple> t;
    std::vector<double> n, phi;
    std::vector<std::vector<glm::vec4>> out;
};
ConeSamples runCone(int count, uint64_t seed, int nodes, bool adversarialPhi = true) {
    Rng rng(seed);
    ConeSamples s;
    std::vector<glm::vec4> in0, in1, in2;
    for (int i = 0; i < count; ++i) {
        s.t.push_back(makeTriple(rng, i));
        const double n = (i % 7 == 0) ? ((i / 7) % 2 ? 1.0 : 1e4) : logUniform(rng, 1, 1e4);
        double phi = rng.uniform(0.05, kPi / 2 - 0.05);
        if (adversarialPhi && i % 11 == 0) phi = 1e-4;
        if (adversarialPhi && i % 11 == 1) phi = kPi / 2 - 1e-4;
        s.n.push_back(float(n));
        s.phi.push_back(float(phi));
        in0.push_back(v4(s.t.back().L, n));
        in1.push_back(v4(s.t.back().V, phi));
        in2.push_back(v4(s.t.back().a, 0.01));
    }
    gl::GpuEvaluator eval{*shading_test::Gpu::get().shaders, "probe/cone.frag", 3, 4};
    eval.setUniform("uConeNodes", nodes);
    s.out = eval.evaluate({in0, in1, in2});
    return s;
}
} // namespace

TEST(ConeGl, HalvesMatchQuadratureOfTheNeedleIntegrals) {
    const int count = 600;
    std::vector<std::array<shading_ref::ConeRef, 2>> refs;
    for (int nodes : {4, 8, 16}) {
        const ConeSamples s = runCone(count, 31, nodes);
        if (refs.empty())
            for (size_t i = 0; i < s.t.size(); ++i)
                refs.push_back({shading_ref::coneHalf(s.t[i].L, s.t[i].V, s.t[i].a, s.phi[i], s.n[i], true),
                                shading_ref::coneHalf(s.t[i].L, s.t[i].V, s.t[i].a, s.phi[i], s.n[i], false)});
        ErrorStats dif, spe, opa, opaSeed, speSeed;
        for (size_t i = 0; i < s.t.size(); ++i) {
            const Triple& t = s.t[i];
            // Seen (nearly) along the cone axis, theta_V and so the front/back split are
            // arbitrary (float noise picks e1): compare the whole cone there.
            const bool alongAxis = glm::length(glm::cross(t.a, t.V)) < 1e-3;
            const double peakD = kPi * kPi / 4, peakO = kPi;
            const double peakS = 0.5 * lobeWidth(s.n[i]) * std::min(kPi, std::sqrt(2 * kPi / s.n[i]));
            for (int half = 0; half < (alongAxis ? 1 : 2); ++half) {
                shading_ref::ConeRef ref = refs[i][half];
                glm::vec4 g = s.out[half][i];
                if (alongAxis) {
                    ref = {refs[i][0].diffuse + refs[i][1].diffuse, refs[i][0].specular + refs[i][1].specular,
                           refs[i][0].opacity + refs[i][1].opacity};
                    g = s.out[0][i] + s.out[1][i];
                }
                // Peaks: diffuse pi * pi/4 (every needle at R_d's maximum, s_v = 1), opacity pi,
                // specular the corrected Eq 9 magnitude (W/2) sqrt(2 pi / n) at unit Jacobian.
                dif.add(std::abs(g.x - ref.diffuse) / peakD);
                spe.add(std::abs(g.y - ref.specular) / std::max(peakS, ref.specular));
                opa.add(std::abs(g.z - ref.opacity) / peakO);
                if (std::getenv("SHADING_DEBUG") && std::abs(g.z - ref.opacity) / peakO > 0.05)
                    std::printf("  i=%zu half=%d phi=%g Va=%g gpu %g ref %g\n", i, half, s.phi[i],
                                glm::dot(t.V, t.a), g.z, ref.opacity);
                if (half == 0 && !alongAxis) {
                    opaSeed.add(std::abs(s.out[2][i].x - ref.opacity) / peakO);
                    speSeed.add(std::abs(s.out[2][i].y - ref.specular) / std::max(peakS, ref.specular));
                }
            }
        }
        std::printf("cone, %2d-point rules: diffuse max %.3g mean %.3g | specular max %.3g mean %.3g | opacity max %.3g mean %.3g (of peak)\n",
                    nodes, dif.maxErr, dif.mean(), spe.maxErr, spe.mean(), opa.maxErr, opa.mean());
        if (nodes == 8) {
            std::printf("seed Eq 11 (front): max %.3g mean %.3g; corrected Eq 9 (front): max %.3g mean %.3g\n",
                        opaSeed.maxErr, opaSeed.mean(), speSeed.maxErr, speSeed.mean());
            EXPECT_LT(dif.maxErr, 0.02);
            EXPECT_LT(spe.maxErr, 0.02);
            EXPECT_LT(opa.maxErr, 0.02);
            EXPECT_GT(opaSeed.maxErr, 10 * opa.maxErr);
        }
    }
}

TEST(ConeGl, StressMillionInputsFiniteAndBounded) {
    const ConeSamples s = runCone(1 << 20, 32, 0);
    long bad = 0;
    for (size_t i = 0; i < s.t.size(); ++i) {
        for (int h = 0; h < 2; ++h) {
            const glm::vec4 g = s.out[h][i];
            // Bounds: s_v R_d <= pi/4, s_v R_s <= 1, s_v <= 1, over a half of length pi.
            const bool ok = std::isfinite(g.x) && std::isfinite(g.y) && std::isfinite(g.z) &&
                            g.x >= 0 && g.x <= kPi * kPi / 4 * (1 + 1e-5) && g.y >= 0 &&
                            g.y <= kPi * (1 + 1e-5) && g.z >= 0 && g.z <= kPi * (1 + 1e-5);
            if (!ok && bad++ < 5) ADD_FAILURE() << i << " half " << h << ": " << g.x << " " << g.y << " " << g.z;
        }
        const glm::vec4 c = s.out[3][i];
        if (!(std::isfinite(c.x) && std::isfinite(c.y) && c.z >= 0 && c.z <= 1) && bad++ < 5)
            ADD_FAILURE() << i << " composite " << c.x << " " << c.y << " " << c.z;
    }
    EXPECT_EQ(bad, 0);
}
