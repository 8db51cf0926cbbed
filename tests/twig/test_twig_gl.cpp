// The twig shader (glsl/lib/twig.glsl, through glsl/probe/twig.frag on the GPU evaluator)
// against the explicit-needle ray caster (explicit_twig.hpp), against level 2 (cone.glsl),
// and for numerical safety. Figures printed here are the ones in docs/twig.md.
#include "twig/explicit_twig.hpp"
#include "shading/gpu_fixture.hpp"

#include "core/rng.hpp"
#include "gl/gpu_evaluator.hpp"
#include "gl/shader_library.hpp"
#include "platform/headless_context.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/mat3x3.hpp>

namespace {

using namespace conifer;
using namespace conifer::twigtest;
constexpr double kPi = 3.14159265358979323846;

// This file's probe, on the executable's one GL context (shading/gpu_fixture.hpp).
gl::GpuEvaluator& probe() {
    static gl::GpuEvaluator p(*shading_test::Gpu::get().shaders, "probe/twig.frag", 4, 3);
    return p;
}

// The shader sees the twig in a rotated frame (axis not along z), to exercise its own frame.
const glm::dmat3& worldFromTwig() {
    static const glm::dmat3 m = [] {
        const glm::dvec3 z = glm::normalize(glm::dvec3(0.3, -0.5, 0.8));
        const glm::dvec3 x = glm::normalize(glm::cross(glm::dvec3(0, 0, 1), z));
        return glm::dmat3(x, glm::cross(z, x), z);
    }();
    return m;
}

struct Config {
    TwigGeometry g;
    glm::dvec3 V, L; // twig space
    double n = 20;
    double chord = 2; // > 1: width average
    std::string label;
};

struct ProbeResult {
    glm::vec4 twig, seed, level2;
};

std::vector<ProbeResult> runProbe(const std::vector<Config>& configs) {
    std::vector<std::vector<glm::vec4>> in(4);
    for (const Config& c : configs) {
        const glm::dvec3 L = worldFromTwig() * c.L, V = worldFromTwig() * c.V;
        const glm::dvec3 axis = worldFromTwig() * glm::dvec3(0, 0, 1);
        in[0].push_back(glm::vec4(glm::vec3(L), float(c.n)));
        in[1].push_back(glm::vec4(glm::vec3(V), float(c.chord)));
        in[2].push_back(glm::vec4(glm::vec3(axis), float(c.g.coneAngle)));
        in[3].push_back(glm::vec4(float(c.g.needlesPerCone), float(c.g.needleRadius),
                                  float(c.g.needleLength), float(c.g.coneSpacing)));
    }
    const auto out = probe().evaluate(in);
    std::vector<ProbeResult> r(configs.size());
    for (size_t i = 0; i < configs.size(); ++i) r[i] = {out[0][i], out[1][i], out[2][i]};
    return r;
}

// First-order band opacity (sum of needle areas), to size the ray cast for ~4000 hits.
double firstOrderOpacity(const TwigGeometry& g, glm::dvec3 V) {
    double area = 0;
    for (int parity = 0; parity < 2; ++parity) {
        for (int j = 0; j < g.needlesPerCone; ++j) {
            const double th = 2 * kPi * j / g.needlesPerCone + parity * kPi / g.needlesPerCone;
            const glm::dvec3 a(std::sin(g.coneAngle) * std::cos(th),
                               std::sin(g.coneAngle) * std::sin(th), std::cos(g.coneAngle));
            const double cv = glm::dot(a, V);
            area += 0.5 * 2 * g.needleRadius * g.needleLength * std::sqrt(1 - cv * cv);
        }
    }
    return area / (2 * g.twigRadius() * g.coneSpacing * std::sqrt(V.x * V.x + V.y * V.y));
}

TwigBandAverage truthFor(const Config& c, std::uint64_t seed) {
    const double alpha = std::clamp(firstOrderOpacity(c.g, c.V), 1e-6, 1.0);
    RayCastOptions o;
    o.seed = seed;
    const double rays = std::clamp(4000.0 / alpha, 4096.0, 400000.0);
    o.samplesAcross = static_cast<int>(std::sqrt(rays * 4));
    o.samplesAlong = std::max(8, static_cast<int>(rays / o.samplesAcross));
    return rayCastTwig(c.g, c.V, c.L, c.n, o);
}

struct Sweep {
    ErrorStats opacity, diffuse, specular, seedOpacity, seedDiffuse, seedSpecular;
};

Sweep compareSweep(const std::vector<Config>& configs, bool print) {
    const auto shaded = runProbe(configs);
    Sweep s;
    for (size_t i = 0; i < configs.size(); ++i) {
        const TwigBandAverage t = truthFor(configs[i], 1000 + i);
        const ProbeResult& p = shaded[i];
        // Floors: a light 2 % of the twig's unshadowed scale counts as "dark" (absolute error).
        const double fo = 0.02, fd = 0.02 * std::max(t.opacity, 0.01), fs = fd;
        const double eo = relError(p.twig.x, t.opacity, fo), ed = relError(p.twig.y, t.diffuse, fd),
                     es = relError(p.twig.z, t.specular, fs);
        const double so = relError(p.seed.x, t.opacity, fo), sd = relError(p.seed.y, t.diffuse, fd),
                     ss = relError(p.seed.z, t.specular, fs);
        s.opacity.add(eo);
        s.diffuse.add(ed);
        s.specular.add(es);
        s.seedOpacity.add(so);
        s.seedDiffuse.add(sd);
        s.seedSpecular.add(ss);
        if (print) {
            std::printf("%-34s truth %.4f %.4f %.4f | twig %+6.1f%% %+6.1f%% %+6.1f%% | seed %+7.1f%% "
                        "%+7.1f%% %+7.1f%%\n",
                        configs[i].label.c_str(), t.opacity, t.diffuse, t.specular, 100 * eo,
                        100 * ed, 100 * es, 100 * so, 100 * sd, 100 * ss);
        }
    }
    auto line = [](const char* name, const ErrorStats& e) {
        std::printf("  %-16s max |err| %6.1f %%  rms %6.1f %%  (%d configurations)\n", name,
                    100 * e.maxAbs, 100 * e.rms(), e.count);
    };
    line("opacity", s.opacity);
    line("diffuse", s.diffuse);
    line("specular", s.specular);
    line("seed opacity", s.seedOpacity);
    line("seed diffuse", s.seedDiffuse);
    line("seed specular", s.seedSpecular);
    return s;
}

std::string label(const char* what, double a, double b, double c, double d) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "%s V(%.0f,%.0f) L(%.0f,%.0f)", what, a, b, c, d);
    return buf;
}

TEST(TwigGl, RealisticPineTwigMatchesExplicitNeedles) {
    const TwigGeometry g = realisticPineTwig();
    std::vector<Config> configs;
    // V: side view, oblique, grazing, near the axis (8°). L: hot spot, opposite, and others.
    for (auto [tv, pv] : {std::pair{90.0, 0.0}, {60.0, 20.0}, {35.0, 0.0}, {8.0, 0.0}, {120.0, 40.0}}) {
        const glm::dvec3 V = dirFromAngles(tv, pv);
        configs.push_back({g, V, V, 20, 2, label("pine L=V", tv, pv, tv, pv)});
        configs.push_back({g, V, -V, 20, 2, label("pine L=-V", tv, pv, 180 - tv, pv + 180)});
        for (auto [tl, pl] : {std::pair{90.0, 90.0}, {45.0, 180.0}, {20.0, 45.0}, {70.0, 10.0},
                              {100.0, 300.0}}) {
            configs.push_back({g, V, dirFromAngles(tl, pl), 20, 2, label("pine", tv, pv, tl, pl)});
        }
    }
    const Sweep s = compareSweep(configs, true);
    // Measured (docs/twig.md): opacity max 7.4 %, diffuse max 19.8 % rms 8.7 %, specular rms
    // 19.8 % (max 67 % at V 8° from the axis); the seed's linear form: 52 % / 100 %.
    EXPECT_LT(s.opacity.maxAbs, 0.10);
    EXPECT_LT(s.diffuse.maxAbs, 0.25);
    EXPECT_LT(s.diffuse.rms(), 0.12);
    EXPECT_LT(s.specular.rms(), 0.25);
    EXPECT_LT(s.specular.maxAbs, 0.80);
}

TEST(TwigGl, DensitySweepMatchesExplicitNeedles) {
    std::vector<Config> configs, inRange;
    for (double A : {0.01, 0.05, 0.18, 0.4, 0.9}) {
        for (double rdh : {0.1, 0.3, 1.0, 3.2, 10.0, 50.0}) {
            const TwigGeometry g = twigWithDensity(A, rdh);
            char what[48];
            std::snprintf(what, sizeof what, "A %.2f R/dh %4.1f", A, rdh);
            configs.push_back({g, dirFromAngles(90, 0), dirFromAngles(60, 120), 20, 2,
                               label(what, 90, 0, 60, 120)});
            configs.push_back({g, dirFromAngles(45, 30), dirFromAngles(90, 200), 20, 2,
                               label(what, 45, 30, 90, 200)});
            configs.push_back({g, dirFromAngles(70, 0), dirFromAngles(70, 0), 20, 2,
                               label(what, 70, 0, 70, 0)});
            // Asserted range: cones up to a realistic coverage (A <= 0.18) stacked at least
            // one per R (R/dh >= 1). Denser cones stacked sparsely overlap within the cone
            // (front/back needles of one cone), which the medium does not model: reported.
            if (A <= 0.18 && rdh >= 1.0) {
                for (int k = 3; k > 0; --k) inRange.push_back(configs[configs.size() - k]);
            }
        }
    }
    std::printf("all densities:\n");
    compareSweep(configs, true);
    std::printf("asserted range (A <= 0.18, R/dh >= 1):\n");
    const Sweep s = compareSweep(inRange, false);
    EXPECT_LT(s.opacity.maxAbs, 0.15);
    EXPECT_LT(s.diffuse.rms(), 0.15);
}

TEST(TwigGl, ChordsMatchExplicitNeedleStrips) {
    // The renderer's per-fragment form: one chord x/R against a ray-cast strip around it.
    const TwigGeometry g = realisticPineTwig();
    const glm::dvec3 V = dirFromAngles(80, 0), L = dirFromAngles(50, 100);
    std::vector<Config> configs;
    const std::vector<double> xs = {-0.9, -0.6, -0.3, -0.1, 0.1, 0.3, 0.6, 0.9};
    for (double x : xs) configs.push_back({g, V, L, 20, x, ""});
    const auto shaded = runProbe(configs);
    ErrorStats eo, ed;
    for (size_t i = 0; i < xs.size(); ++i) {
        RayCastOptions o;
        o.samplesAcross = 60;
        o.samplesAlong = 200;
        const TwigBandAverage t = rayCastTwigStrip(g, V, L, 20, xs[i] - 0.02, xs[i] + 0.02, o);
        const double a = relError(shaded[i].twig.x, t.opacity, 0.05);
        const double d = relError(shaded[i].twig.y, t.diffuse, 0.02);
        eo.add(a);
        ed.add(d);
        std::printf("chord x/R %+.2f: truth opacity %.4f diffuse %.4f | twig %.4f (%+.1f %%) %.4f (%+.1f %%)\n",
                    xs[i], t.opacity, t.diffuse, shaded[i].twig.x, 100 * a, shaded[i].twig.y, 100 * d);
    }
    // Measured: opacity within 5.3 %, diffuse up to 47 % (the shadow side of a chord).
    EXPECT_LT(eo.maxAbs, 0.08);
    EXPECT_LT(ed.maxAbs, 0.55);
}

TEST(TwigGl, SparseTwigEqualsTheSumOfLevel2Cones) {
    // Eq 10 over the band: at low density the twig's opacity (and its light, shadows being
    // second order) is the sum over its cones of the level-2 cone's.
    std::vector<Config> configs;
    for (double rdh : {0.1, 0.3}) {
        const TwigGeometry g = twigWithDensity(0.01, rdh);
        for (auto [tv, pv, tl, pl] : {std::tuple{90.0, 0.0, 60.0, 120.0}, {45.0, 30.0, 90.0, 200.0},
                                      {20.0, 0.0, 70.0, 90.0}, {70.0, 0.0, 70.0, 0.0}}) {
            configs.push_back({g, dirFromAngles(tv, pv), dirFromAngles(tl, pl), 20, 2, ""});
        }
    }
    const auto r = runProbe(configs);
    ErrorStats eo, ed, es;
    for (size_t i = 0; i < r.size(); ++i) {
        const double o = r[i].twig.x / r[i].level2.x - 1;
        const double d = r[i].twig.y / r[i].level2.y - 1;
        const double s = r[i].level2.z > 1e-6 ? r[i].twig.z / r[i].level2.z - 1 : 0.0;
        eo.add(o);
        ed.add(d);
        es.add(s);
        std::printf("sparse twig %zu: level-2 sum opacity %.5f diffuse %.5f specular %.5f | twig "
                    "%+.2f %% %+.2f %% %+.2f %%\n",
                    i, r[i].level2.x, r[i].level2.y, r[i].level2.z, 100 * o, 100 * d, 100 * s);
    }
    EXPECT_LT(eo.maxAbs, 0.02);
    EXPECT_LT(ed.maxAbs, 0.04);
    EXPECT_LT(es.maxAbs, 0.08);
}

TEST(TwigGl, MillionRandomAndAdversarialInputsStayFinite) {
    Rng rng(7);
    auto randomUnit = [&]() {
        const double z = rng.uniform(-1, 1), p = rng.uniform(0, 2 * kPi), s = std::sqrt(1 - z * z);
        return glm::vec3(float(s * std::cos(p)), float(s * std::sin(p)), float(z));
    };
    const int total = 1 << 20;
    std::vector<std::vector<glm::vec4>> in(4, std::vector<glm::vec4>(total));
    const glm::vec3 axis = glm::normalize(glm::vec3(0.2f, 0.1f, 1.0f));
    for (int i = 0; i < total; ++i) {
        glm::vec3 V = randomUnit(), L = randomUnit(), ax = randomUnit();
        float N = float(1 + rng.below(200)), r = float(std::pow(10.0, rng.uniform(-7, -1.5)));
        float l = float(std::pow(10.0, rng.uniform(-3, 0))), phi = float(rng.uniform(0, kPi / 2));
        float dh = float(std::pow(10.0, rng.uniform(-6, 0))), n = float(std::pow(10.0, rng.uniform(0, 4)));
        float chord = float(rng.uniform(-1.2, 1.2));
        switch (i % 16) { // adversarial: the degenerate cases, one each
        case 1: V = ax; break;                   // eye along the axis
        case 2: L = ax; break;                   // light along the axis
        case 3: L = V; break;                    // hot spot
        case 4: L = -V; break;                   // back light
        case 5: V = ax; L = -ax; break;
        case 6: phi = 0; break;                  // needles along the axis
        case 7: phi = float(kPi / 2); chord = 0; break;
        case 8: r = 0; break;
        case 9: dh = 0; break;
        case 10: chord = (i & 32) ? 1.0f : -1.0f; break; // the rim
        case 11: chord = 0; L = V; break;        // through the axis, hot spot
        case 12: r = l; N = 200; dh = 1e-6f; break; // solid
        case 13: n = 1e4f; L = V; break;
        default: break;
        }
        if (i % 64 == 15) chord = 2;
        in[0][i] = glm::vec4(L, n);
        in[1][i] = glm::vec4(V, chord);
        in[2][i] = glm::vec4(i % 3 ? ax : axis, phi);
        in[3][i] = glm::vec4(N, r, l, dh);
    }
    const auto t0 = std::chrono::steady_clock::now();
    const auto out = probe().evaluate(in);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("%d inputs evaluated in %.2f s\n", total, s);
    int bad = 0;
    for (int i = 0; i < total; ++i) {
        for (int k = 0; k < 2; ++k) { // twig and seed-linear variant
            const glm::vec4 v = out[k][i];
            const bool ok = std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z) &&
                            v.x >= 0 && v.x <= 1 && v.y >= 0 && v.z >= 0;
            if (!ok && bad++ < 10) {
                std::printf("bad output %d of sample %d (case %d): %g %g %g\n", k, i, i % 16, v.x, v.y, v.z);
            }
        }
    }
    EXPECT_EQ(bad, 0);
}

} // namespace
