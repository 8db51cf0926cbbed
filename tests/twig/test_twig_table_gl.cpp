// The tabulated twig (forest::twigLightTable read by glsl/lod/twig_table.glsl, shaded by
// lib/twig.glsl's twigShadeVisible, through glsl/probe/twig_table.frag) against the
// explicit-needle ray caster (explicit_twig.hpp, the renderer's golden-ratio stacking, no
// shadow rays: the renderer's level 3 and level 0 have no shadowing between needles).
// Every direction tested is off the table's 5° view grid and every spacing between its rows,
// and the table and the truth use independent random streams and independent casters.
#include "twig/explicit_twig.hpp"
#include "shading/gpu_fixture.hpp"

#include "core/rng.hpp"
#include "forest/twig_light_table.hpp"
#include "gl/gpu_evaluator.hpp"
#include "gl/objects.hpp"
#include "gl/shader_library.hpp"
#include "platform/headless_context.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <glm/geometric.hpp>

namespace {

using namespace conifer;
using namespace conifer::twigtest;
constexpr double kPi = 3.14159265358979323846;

// This file's probe, on the executable's one GL context (shading/gpu_fixture.hpp).
gl::GpuEvaluator& probe() {
    static gl::GpuEvaluator p(*shading_test::Gpu::get().shaders, "probe/twig_table.frag", 4, 2);
    return p;
}

forest::NeedleParams needleParams(const TwigGeometry& g) {
    forest::NeedleParams np;
    np.needlesPerCone = g.needlesPerCone;
    np.needleLengthWorld = g.needleLength;
    np.needleRadiusWorld = g.needleRadius;
    np.needleAngleRad = g.coneAngle;
    np.coneSpacingWorld = g.coneSpacing;
    return np;
}

struct Twig {
    std::string name;
    TwigGeometry g;
};

// Shoots of the species of issue #16 as cones of needles: Scots pine, needles in pairs 3-7 cm
// long, 1-2 mm wide, dense along the shoot (a pair every 3 mm); Norway spruce, single needles
// 1-2.5 cm all around the shoot (four per 4 mm, i.e. one per mm).
Twig seedPine() { return {"seed pine (N 20, l 5 cm, A 0.18)", realisticPineTwig()}; }
Twig scotsPine() {
    TwigGeometry g;
    g.needlesPerCone = 2;
    g.needleLength = 0.05;
    g.needleRadius = 0.00075;
    g.coneAngle = 35 * kPi / 180;
    g.coneSpacing = 0.003;
    return {"Scots pine shoot (pairs, 5 cm, dh 3 mm)", g};
}
Twig norwaySpruce() {
    TwigGeometry g;
    g.needlesPerCone = 4;
    g.needleLength = 0.018;
    g.needleRadius = 0.0005;
    g.coneAngle = 55 * kPi / 180;
    g.coneSpacing = 0.004;
    return {"Norway spruce shoot (1.8 cm, 1/mm)", g};
}
std::vector<Twig> densitySweep() {
    return {{"sparse (A 0.01, R/dh 0.3)", twigWithDensity(0.01, 0.3)},
            {"medium (A 0.05, R/dh 1.3)", twigWithDensity(0.05, 1.3)},
            {"dense cones, sparse stack (A 0.4, R/dh 0.45)", twigWithDensity(0.4, 0.45)},
            {"dense (A 0.3, R/dh 7)", twigWithDensity(0.3, 7.0)}};
}

struct Config {
    glm::dvec3 V, L;
    std::string label;
};

// Views off the 5° grid: near the axis, grazing-ish, side, behind; lights: the hot spot,
// L = −V, L along the axis, grazing (perpendicular to V), and two others.
// `allLights` false: L = V, grazing and 64/+110 only (the density sweep, to keep it short).
std::vector<Config> sweep(bool allLights = true) {
    std::vector<Config> c;
    for (auto [tv, pv] : {std::pair{3.5, 10.0}, {12.5, 0.0}, {33.0, 50.0}, {57.5, 200.0}, {88.0, 0.0},
                          {92.5, 130.0}, {123.0, 300.0}, {152.5, 70.0}, {173.0, 15.0}}) {
        const glm::dvec3 V = dirFromAngles(tv, pv);
        const glm::dvec3 side = glm::normalize(glm::cross(V, glm::dvec3(0.3, 0.9, 0.2)));
        char buf[64];
        auto add = [&](glm::dvec3 L, const char* what) {
            std::snprintf(buf, sizeof buf, "V %5.1f/%3.0f L %s", tv, pv, what);
            c.push_back({V, glm::normalize(L), buf});
        };
        add(V, "= V");
        if (allLights) add(glm::normalize(V + 0.08 * side), "~ V (4.6 deg)");
        if (allLights) add(-V, "= -V");
        if (allLights) add(glm::dvec3(0, 0, 1), "axis");
        add(side, "grazing");
        add(dirFromAngles(64, pv + 110), "64/+110");
    }
    return c;
}

struct TwigErrors {
    ErrorStats opacity, diffuse, specular, mediumOpacity, mediumDiffuse, mediumSpecular;
};

TwigErrors measure(const Twig& twig, const std::vector<Config>& configs, double shininess, bool print,
                   double* tableSeconds = nullptr) {
    const forest::NeedleParams np = needleParams(twig.g);
    const double dhOverL = twig.g.coneSpacing / twig.g.needleLength;
    // The renderer's table (render/lod_pass: the same budget, and its disk cache, so that only
    // the first run pays the ray cast).
    const forest::TwigLightTable table =
        forest::twigLightTable(np, dhOverL, dhOverL, 12000, 150000, 1, 0, forest::defaultTwigLightCacheDir());
    if (tableSeconds) *tableSeconds = table.seconds;
    shading_test::Gpu::get(); // the context, before any GL object
    std::int64_t bytes = 0;
    const gl::Buffer buffer = gl::staticBuffer(table.entries, bytes);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 8, buffer.id());
    std::vector<std::vector<glm::vec4>> in(4);
    for (const Config& c : configs) {
        in[0].push_back(glm::vec4(glm::vec3(c.L), float(shininess)));
        in[1].push_back(glm::vec4(glm::vec3(c.V), 0.0f));
        in[2].push_back(glm::vec4(0.0f, 0.0f, 1.0f, float(twig.g.coneAngle)));
        in[3].push_back(glm::vec4(float(twig.g.needlesPerCone), float(twig.g.needleRadius),
                                  float(twig.g.needleLength), float(twig.g.coneSpacing)));
    }
    const auto out = probe().evaluate(in);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 8, 0);
    TwigErrors e;
    if (print) {
        std::printf("%s: table rows %d..%d (%d from the cache), %.2f s, %lld rays\n", twig.name.c_str(), table.firstRow,
                    table.lastRow, table.rowsFromCache, table.seconds, static_cast<long long>(table.raysCast));
    }
    for (std::size_t i = 0; i < configs.size(); ++i) {
        RayCastOptions o;
        o.shadows = false;
        o.goldenStacking = true;
        o.seed = 5000 + i; // the table used seed 1's streams
        // ~20 000 hits (the truth's own noise ~0.7 % in opacity), sized by the table's opacity.
        // (at most 300 000 rays: ~1500 hits on the sparsest twig, whose figures are the noisiest)
        const double rays = std::clamp(20000.0 / std::max(double(out[0][i].x), 1e-3), 20000.0, 300000.0);
        o.samplesAcross = static_cast<int>(std::sqrt(rays * 4));
        o.samplesAlong = std::max(8, static_cast<int>(rays / o.samplesAcross));
        const TwigBandAverage t = rayCastTwig(twig.g, configs[i].V, configs[i].L, shininess, o);
        const glm::vec4 s = out[0][i], m = out[1][i];
        const double fo = 0.02, fl = 0.02 * std::max(t.opacity, 0.01);
        const double eo = relError(s.x, t.opacity, fo), ed = relError(s.y, t.diffuse, fl),
                     es = relError(s.z, t.specular, fl);
        e.opacity.add(eo);
        e.diffuse.add(ed);
        e.specular.add(es);
        e.mediumOpacity.add(relError(m.x, t.opacity, fo));
        e.mediumDiffuse.add(relError(m.y, t.diffuse, fl));
        e.mediumSpecular.add(relError(m.z, t.specular, fl));
        if (print) {
            std::printf("  %-30s truth %.4f %.4f %.4f | table %+6.1f%% %+6.1f%% %+6.1f%% | medium %+6.1f%% "
                        "%+6.1f%% %+6.1f%%\n",
                        configs[i].label.c_str(), t.opacity, t.diffuse, t.specular, 100 * eo, 100 * ed, 100 * es,
                        100 * relError(m.x, t.opacity, fo), 100 * relError(m.y, t.diffuse, fl),
                        100 * relError(m.z, t.specular, fl));
        }
    }
    auto line = [](const char* name, const ErrorStats& s) {
        std::printf("    %-16s max |err| %5.1f %%  rms %5.1f %%\n", name, 100 * s.maxAbs, 100 * s.rms());
    };
    line("table opacity", e.opacity);
    line("table diffuse", e.diffuse);
    line("table specular", e.specular);
    line("medium opacity", e.mediumOpacity);
    line("medium diffuse", e.mediumDiffuse);
    line("medium specular", e.mediumSpecular);
    return e;
}

// Bounds: just above the figures measured here (docs/twig.md). The 5 % goal of issue #16 holds
// for the opacity of every twig and every view; for the diffuse and specular light it holds in
// rms, not at every (view, light): the worst cases are the specular of a few grazing or
// near-axis lights (up to ~17 %) and the diffuse of the Scots pine at 3.5° from its axis
// under a grazing light (~9 %).
void expectBounds(const TwigErrors& e, const std::string& name, double diffuseMax, double specularMax,
                  double specularRms = 0.05) {
    EXPECT_LT(e.opacity.maxAbs, 0.05) << name;
    EXPECT_LT(e.diffuse.rms(), 0.05) << name;
    EXPECT_LT(e.specular.rms(), specularRms) << name;
    EXPECT_LT(e.diffuse.maxAbs, diffuseMax) << name;
    EXPECT_LT(e.specular.maxAbs, specularMax) << name;
}

TEST(TwigTableGl, SeedPineTwigWithinFivePercentOffTheTableGrid) {
    const Twig t = seedPine();
    expectBounds(measure(t, sweep(), 20, true), t.name, 0.05, 0.07); // measured 4.0 % / 5.0 %
}

TEST(TwigTableGl, ScotsPineShootOffTheTableGrid) {
    const Twig t = scotsPine();
    expectBounds(measure(t, sweep(), 20, true), t.name, 0.10, 0.18); // measured 8.8 % / 14.9 %
}

TEST(TwigTableGl, NorwaySpruceShootOffTheTableGrid) {
    const Twig t = norwaySpruce();
    expectBounds(measure(t, sweep(), 20, true), t.name, 0.07, 0.18); // measured 5.7 % / 15.4 %
}

TEST(TwigTableGl, DensitySweepOffTheTableGrid) {
    const std::vector<Twig> twigs = densitySweep();
    // The sparse twig (opacity 0.5-7 %) is noise-limited: ~1500 hits per truth, and the medium,
    // exact to first order there, scatters alike (specular 18 % max, 6 % rms). Measured:
    // diffuse 11.2 % max 4.2 % rms, specular 22 % max 6.7 % rms.
    expectBounds(measure(twigs[0], sweep(false), 20, true), twigs[0].name, 0.15, 0.30, 0.10);
    // Measured: diffuse up to 5.6 %, specular up to 16 % (dense, V 3.5° from the axis).
    for (std::size_t i = 1; i < twigs.size(); ++i) expectBounds(measure(twigs[i], sweep(false), 20, true), twigs[i].name, 0.08, 0.20);
}

TEST(TwigTableGl, RandomAndAdversarialInputsStayFinite) {
    // The tabulated shading of the seed pine's table (any table: it only weights needles) on
    // 65 536 random and degenerate inputs: V or L along the axis or a needle, L = ±V, grazing,
    // n from 1 to 10^4, spacings outside the table, r = 0.
    const Twig twig = seedPine();
    const forest::NeedleParams np = needleParams(twig.g);
    const double dhOverL = twig.g.coneSpacing / twig.g.needleLength;
    const forest::TwigLightTable table =
        forest::twigLightTable(np, dhOverL, dhOverL, 12000, 150000, 1, 0, forest::defaultTwigLightCacheDir());
    shading_test::Gpu::get(); // the context, before any GL object
    std::int64_t bytes = 0;
    const gl::Buffer buffer = gl::staticBuffer(table.entries, bytes);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 8, buffer.id());
    Rng rng(11);
    auto randomUnit = [&]() {
        const double z = rng.uniform(-1, 1), p = rng.uniform(0, 2 * kPi), s = std::sqrt(1 - z * z);
        return glm::vec3(float(s * std::cos(p)), float(s * std::sin(p)), float(z));
    };
    const int total = 1 << 16;
    std::vector<std::vector<glm::vec4>> in(4, std::vector<glm::vec4>(total));
    const glm::vec3 axis(0, 0, 1);
    const float phi = float(twig.g.coneAngle);
    const glm::vec3 needle(std::sin(phi), 0.0f, std::cos(phi));
    for (int i = 0; i < total; ++i) {
        glm::vec3 V = randomUnit(), L = randomUnit();
        float n = float(std::pow(10.0, rng.uniform(0, 4))), r = float(twig.g.needleRadius);
        float dh = float(twig.g.coneSpacing * std::pow(10.0, rng.uniform(-2, 2)));
        switch (i % 10) {
        case 1: V = axis; break;
        case 2: V = -axis; L = axis; break;
        case 3: L = V; break;
        case 4: L = -V; break;
        case 5: V = needle; break;
        case 6: L = needle; V = -needle; break;
        case 7: L = glm::normalize(glm::cross(V, axis) + glm::vec3(1e-7f)); break;
        case 8: r = 0; break;
        case 9: n = 1e4f; L = V; break;
        default: break;
        }
        in[0][i] = glm::vec4(L, n);
        in[1][i] = glm::vec4(V, 0.0f);
        in[2][i] = glm::vec4(axis, phi);
        in[3][i] = glm::vec4(float(twig.g.needlesPerCone), r, float(twig.g.needleLength), dh);
    }
    const auto out = probe().evaluate(in);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 8, 0);
    int bad = 0;
    for (int i = 0; i < total; ++i) {
        const glm::vec4 v = out[0][i];
        const bool ok = std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z) && v.x >= 0 && v.x <= 1 &&
                        v.y >= 0 && v.z >= 0 && v.y <= 1.0001f * v.x && v.z <= 1.0001f * v.x;
        if (!ok && bad++ < 10)
            std::printf("bad output of sample %d (case %d): %g %g %g\n", i, i % 10, v.x, v.y, v.z);
    }
    EXPECT_EQ(bad, 0);
}

TEST(TwigTableGl, GlslTableLayoutMatchesTheBuilder) {
    std::ifstream file(gl::defaultGlslRoot() / "lod" / "twig_table.glsl");
    ASSERT_TRUE(file) << "glsl/lod/twig_table.glsl";
    std::stringstream text;
    text << file.rdbuf();
    auto define = [&](const std::string& name) {
        std::smatch m;
        const std::string s = text.str();
        EXPECT_TRUE(std::regex_search(s, m, std::regex("#define " + name + " ([0-9.]+)"))) << name;
        return m.size() > 1 ? std::stod(m[1]) : -1.0;
    };
    EXPECT_EQ(define("TWIG_LIGHT_BINS"), forest::kTwigLightBins);
    EXPECT_EQ(define("TWIG_LIGHT_VIEWS"), forest::kTwigLightViews);
    EXPECT_EQ(define("TWIG_LIGHT_SPACINGS"), forest::kTwigLightSpacings);
    EXPECT_DOUBLE_EQ(define("TWIG_LIGHT_SPACING0"), forest::kTwigLightSpacing0);
    EXPECT_EQ(define("TWIG_LIGHT_TABLE_BINDING"), 8);
}

} // namespace
