// Sun shadows and aerial perspective (README, Shadows; docs/shadows.md), through a headless
// context: the ground's transmittance under one pine at each level against a ray cast through
// its explicit needles and wood, no shadowed pixel on a flat lit terrain (no acne), a shadow
// that moves smoothly with the sun (no texel crawl), the fog's closed form against quadrature.
#include "gl/gpu_evaluator.hpp"
#include "render/frame_renderer.hpp"
#include "render/lod_clusters.hpp"
#include "render/shadow_pass.hpp"
#include "scene/scene.hpp"
#include "support/capped_cylinder.hpp"
#include "support/gl_suite.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstddef>
#include <cstdio>
#include <glm/geometric.hpp>
#include <algorithm>
#include <random>
#include <unordered_map>

using namespace conifer;

namespace {

// A flat terrain (height 0), `trees` of the simple pine of single_simple_pine.json, sun 0 at
// `elevationDeg` above the horizon and azimuth 30 degrees, its map at `resolution`.
std::string shadowScene(double elevationDeg, int resolution, const std::string& trees, double extent = 40) {
    const double e = elevationDeg * M_PI / 180, a = 30 * M_PI / 180;
    char sun[256];
    std::snprintf(sun, sizeof sun, R"([%.9f, %.9f, %.9f])", std::cos(e) * std::cos(a), std::sin(e), std::cos(e) * std::sin(a));
    return std::string(R"({ "seed": 11, "camera": { "eye": [0, 30, 30], "target": [0, 0, 0], "fov": 50 },
      "terrain": { "mountains": 1, "subdivisions": 4, "extent": )") + std::to_string(extent) + R"(, "height": 0 },
      "lights": { "suns": [ { "direction": )" + sun + R"(, "color": [1, 1, 1], "intensity": 2,
                              "shadows": { "resolution": )" + std::to_string(resolution) + R"( } } ],
                  "sky": { "color": [1, 1, 1], "intensity": 0.3 } },
      "prototypes": [ { "name": "simple_pine", "grammar": "simple_pine.lsys", "defines": { "BRANCHES": 16, "CONES": 40 },
          "needles": { "per_cone": 16, "length": 0.35, "radius": 0.0035, "angle": 45 } } ],
      "forest": { "trees": [ )" + trees + " ] } }";
}

// The explicit tree in world space for the ray cast: needles (true cylinders) and wood
// (capped cylinders of the segment's mean radius), binned on a grid in the plane normal to L.
class ExplicitShadowCaster {
public:
    ExplicitShadowCaster(const world::World& world, glm::dvec3 L) : L_(glm::normalize(L)) {
        const glm::dvec3 helper = std::abs(L_.y) > 0.999 ? glm::dvec3(0, 0, -1) : glm::dvec3(0, 1, 0);
        right_ = glm::normalize(glm::cross(helper, L_));
        up_ = glm::cross(L_, right_);
        for (const forest::TreeInstance& t : world.instances) {
            const forest::TreeModel& m = world.prototypes[t.prototype].model;
            auto toWorld = [&](glm::dvec3 p) { return glm::dvec3(render::treePointToWorld(t, glm::vec3(p))); };
            for (const forest::TwigPlacement& twig : m.twigs)
                for (const forest::Needle& n : forest::twigNeedles(m.cone, twig))
                    add(toWorld(n.base), toWorld(n.tip()), n.radiusWorld * t.scale);
            for (const forest::BranchSegment& s : m.segments)
                if (s.lengthWorld > 0)
                    add(toWorld(s.base), toWorld(s.base + s.axis * s.lengthWorld),
                        0.5 * (s.radiusBaseWorld + s.radiusTopWorld) * t.scale);
        }
    }
    // 1 when the ray from P towards the sun meets nothing, else 0.
    double transmittance(glm::dvec3 P) const {
        const glm::dvec2 q(glm::dot(P, right_), glm::dot(P, up_));
        auto it = grid_.find(key(q));
        if (it == grid_.end()) return 1.0;
        for (std::uint32_t i : it->second) {
            const Cylinder& c = cylinders_[i];
            conifer::testing::CylinderInterval hit;
            if (conifer::testing::cappedCylinderInterval(c.base, c.axis, c.radius, c.length, P, L_, hit) && hit.exit > 0) return 0.0;
        }
        return 1.0;
    }

private:
    struct Cylinder {
        glm::dvec3 base, axis;
        double radius, length;
    };
    static constexpr double kCell = 0.05;
    static long long key(glm::dvec2 q) {
        return (static_cast<long long>(std::floor(q.x / kCell)) << 32) ^ (static_cast<long long>(std::floor(q.y / kCell)) & 0xffffffffLL);
    }
    void add(glm::dvec3 a, glm::dvec3 b, double r) {
        const double len = glm::length(b - a);
        if (!(len > 0)) return;
        const auto index = static_cast<std::uint32_t>(cylinders_.size());
        cylinders_.push_back({a, (b - a) / len, r, len});
        const glm::dvec2 pa(glm::dot(a, right_), glm::dot(a, up_)), pb(glm::dot(b, right_), glm::dot(b, up_));
        const glm::dvec2 lo = glm::min(pa, pb) - r, hi = glm::max(pa, pb) + r;
        for (double x = std::floor(lo.x / kCell); x <= std::floor(hi.x / kCell); ++x)
            for (double y = std::floor(lo.y / kCell); y <= std::floor(hi.y / kCell); ++y)
                grid_[key({(x + 0.5) * kCell, (y + 0.5) * kCell})].push_back(index);
    }
    glm::dvec3 L_, right_, up_;
    std::vector<Cylinder> cylinders_;
    std::unordered_map<long long, std::vector<std::uint32_t>> grid_;
};

// Ground points (y = 0) on an n x n grid over the box that holds the shadow of the tree's
// bounding sphere, the sun at L.
std::vector<glm::vec4> groundGrid(const world::World& world, glm::vec3 L, int n, float& cellArea) {
    const forest::TreeInstance& t = world.instances[0];
    const forest::TreeModel& m = world.prototypes[t.prototype].model;
    const glm::vec3 c = render::treePointToWorld(t, glm::vec3(m.sphereCentre));
    const float r = t.scale * static_cast<float>(m.sphereRadiusWorld);
    const glm::vec3 g = c - L * (c.y / L.y);
    const float half = r / L.y;
    std::vector<glm::vec4> points;
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i)
            points.push_back({g.x + half * (2.0f * (i + 0.5f) / n - 1.0f), 0.0f, g.z + half * (2.0f * (j + 0.5f) / n - 1.0f), 0});
    cellArea = (2 * half / n) * (2 * half / n);
    return points;
}

class ShadowGl : public conifer::testing::GlSuite {
protected:
    // Renders one frame of `s` at `level` (the sun maps with it) and returns, per ground point,
    // (visibility of sun 0, trees' transmittance, relief visibility, inside the map).
    std::vector<glm::vec4> groundVisibility(const scene::Scene& s, const std::string& level, const std::vector<glm::vec4>& points,
                                            render::FrameRenderer* reuse = nullptr) {
        std::unique_ptr<render::FrameRenderer> own;
        render::FrameRenderer* r = reuse;
        if (!r) {
            own = std::make_unique<render::FrameRenderer>(*shaders_, s);
            r = own.get();
        }
        scene::LodSettings lod = s.lod;
        lod.level = level;
        r->setLod(lod);
        render::RenderTarget target(16, 16);
        r->render(render::sceneCamera(s), target);
        gl::GpuEvaluator probe(*shaders_, "probe/sun_shadow.frag", 2, 1);
        std::vector<glm::vec4> normals(points.size(), glm::vec4(0, 1, 0, 0));
        return probe.evaluate({points, normals})[0];
    }
};

} // namespace

// The ground's shadow under one pine, each level against the explicit needles: the shadow's
// darkness integrated over the ground, sum (1 - T) dA, against a ray cast (exact union of
// needles and wood) from the same points.
TEST_F(ShadowGl, GroundTransmittanceUnderOnePineAtEachLevelMatchesExplicitNeedles) {
    const int resolution = std::getenv("CONIFER_SHADOW_RES") ? std::atoi(std::getenv("CONIFER_SHADOW_RES")) : 1024;
    const scene::Scene s = scene::parseScene(shadowScene(50, resolution, R"({ "position": [0, 0], "rotation": 20 })"), "shadow.json",
                                             scene::defaultAssetsRoot() / "scenes");
    render::FrameRenderer renderer(*shaders_, s);
    const glm::vec3 L = s.lights.suns[0].dirToLight;
    float cellArea = 0;
    const std::vector<glm::vec4> points = groundGrid(renderer.world(), L, 200, cellArea);
    const ExplicitShadowCaster reference(renderer.world(), glm::dvec3(L));
    double occludedRef = 0;
    for (const glm::vec4& p : points) occludedRef += (1.0 - reference.transmittance(glm::dvec3(p))) * cellArea;
    ASSERT_GT(occludedRef, 1.0); // m^2: the shadow is on the grid
    // Goal 5 % (issue #15), met at every level. Level 4 casts through its own volume
    // (glsl/lod/tree_volume.frag, SHADOW_CASTER): -0.1 % here, -0.6 ... -0.1 % at 256-2048
    // texels. Level 3: -1.5 % here (-0.8 / -1.5 / -1.7 % at 256 / 512 / 2048 texels) since its
    // resolved twigs reach the last cone's tips and carry the twig's union in their chords'
    // optical depth (lod/strip.vert, lod/twig_light.glsl); it was -4.8 % (-1.1 ... -5.1 %), the
    // union spread over the cylinder alone and clamped where the chords were dense
    // (docs/shadows.md).
    const double bound[5] = {0.05, 0.05, 0.05, 0.05, 0.05};
    for (int level = 0; level <= 4; ++level) {
        const std::vector<glm::vec4> v = groundVisibility(s, std::to_string(level), points, &renderer);
        double occluded = 0, reliefMin = 1;
        for (std::size_t i = 0; i < v.size(); ++i) {
            ASSERT_EQ(v[i].w, 1.0f) << "ground point outside the map";
            occluded += (1.0 - v[i].x) * cellArea;
            reliefMin = std::min(reliefMin, double(v[i].z));
        }
        const double error = occluded / occludedRef - 1.0;
        std::printf("[shadow] level %d: occluded %.3f m^2, explicit needles %.3f m^2, error %+.2f %% (map %d texels, texel %.4f m)\n",
                    level, occluded, occludedRef, 100 * error, resolution,
                    render::sunShadowFrame(L, render::worldBounds(renderer.world()), resolution).texelWorld);
        EXPECT_GE(reliefMin, 0.999) << "level " << level << ": the flat ground shadows itself";
        EXPECT_LE(std::abs(error), bound[level]) << "level " << level;
    }
}

// A flat terrain without trees, lit from low to high suns: no pixel darker with shadows on
// than off (no acne), at every sun elevation.
TEST_F(ShadowGl, FlatLitTerrainHasNoShadowedPixel) {
    for (double elevation : {3.0, 10.0, 30.0, 75.0}) {
        std::string text = shadowScene(elevation, 1024, "", 400);
        // No trees and no prototypes: the terrain alone.
        const std::size_t at = text.rfind(',', text.find(R"("prototypes")"));
        text = text.substr(0, at) + " }";
        scene::Scene on = scene::parseScene(text, "flat.json", ".");
        on.image = {256, 144, 1};
        on.camera.eye = {-150, 12, -150};
        on.camera.target = {100, 0, 100};
        scene::Scene off = on;
        off.lights.suns[0].shadows.enabled = false;
        render::RenderTarget target(256, 144);
        render::FrameRenderer a(*shaders_, on), b(*shaders_, off);
        a.render(render::sceneCamera(on), target);
        EXPECT_EQ(a.stats().shadowMapsRendered, 1u);
        const image::LinearImage withShadows = target.read();
        b.render(render::sceneCamera(off), target);
        const image::LinearImage without = target.read();
        std::size_t shadowed = 0, ground = 0;
        float worst = 1;
        for (std::size_t i = 0; i < without.rgba.size(); i += 4) {
            const float ref = without.rgba[i + 1];
            if (withShadows.rgba[i + 1] == without.rgba[i + 1] && withShadows.rgba[i] == without.rgba[i]) {
                if (ref > 0) ++ground;
                continue;
            }
            ++ground;
            const float ratio = withShadows.rgba[i + 1] / std::max(ref, 1e-12f);
            worst = std::min(worst, ratio);
            if (ratio < 0.999f) ++shadowed;
        }
        std::printf("[shadow] flat terrain, sun %.0f deg: %zu of %zu pixels shadowed, worst ratio %.6f\n", elevation, shadowed,
                    ground, worst);
        EXPECT_EQ(shadowed, 0u) << "sun elevation " << elevation;
    }
    // The same count finds the relief's own shadows when there are some: a 60 m relief under a
    // sun 4 degrees high.
    std::string text = shadowScene(4, 1024, "", 400);
    text = text.substr(0, text.rfind(',', text.find(R"("prototypes")"))) + " }";
    text.replace(text.find(R"("height": 0)"), std::string(R"("height": 0)").size(), R"("height": 60)");
    scene::Scene on = scene::parseScene(text, "relief.json", ".");
    on.terrain.subdivisions = 8;
    on.camera.eye = {-150, 80, -150};
    on.camera.target = {0, 0, 0};
    scene::Scene off = on;
    off.lights.suns[0].shadows.enabled = false;
    render::RenderTarget target(256, 144);
    render::FrameRenderer a(*shaders_, on), b(*shaders_, off);
    a.render(render::sceneCamera(on), target);
    const image::LinearImage withShadows = target.read();
    b.render(render::sceneCamera(off), target);
    const image::LinearImage without = target.read();
    std::size_t shadowed = 0;
    for (std::size_t i = 0; i < without.rgba.size(); i += 4)
        if (withShadows.rgba[i + 1] < 0.999f * without.rgba[i + 1]) ++shadowed;
    std::printf("[shadow] 60 m relief, sun 4 deg: %zu of %zu pixels shadowed by the relief\n", shadowed, without.rgba.size() / 4);
    EXPECT_GT(shadowed, without.rgba.size() / 4 / 50);
}

// A sun sweep of 1 degree in 20 steps: the shadow's centroid along the ground moves smoothly
// (its deviation from a quadratic fit stays far below a texel) and its darkness stays the same.
TEST_F(ShadowGl, ShadowMovesSmoothlyWithTheSun) {
    const std::string trees = R"({ "position": [0, 0], "rotation": 20 })";
    scene::Scene s = scene::parseScene(shadowScene(40, 1024, trees), "sweep.json", scene::defaultAssetsRoot() / "scenes");
    render::FrameRenderer renderer(*shaders_, s);
    float cellArea = 0;
    // One grid for the whole sweep, over the shadow at the sweep's middle.
    const std::vector<glm::vec4> points = groundGrid(renderer.world(), s.lights.suns[0].dirToLight, 200, cellArea);
    const int steps = 21;
    std::vector<double> t, centroid, darkness;
    float texel = 0;
    for (int k = 0; k < steps; ++k) {
        const double elevation = 39.5 + 1.0 * k / (steps - 1);
        const double e = elevation * M_PI / 180, a = 30 * M_PI / 180;
        s.lights.suns[0].dirToLight = glm::vec3(std::cos(e) * std::cos(a), std::sin(e), std::cos(e) * std::sin(a));
        const std::vector<glm::vec4> v = groundVisibility(s, "auto", points, &renderer);
        texel = render::sunShadowFrame(s.lights.suns[0].dirToLight, render::worldBounds(renderer.world()), 1024).texelWorld;
        // Along the shadow's direction on the ground (away from the sun's azimuth).
        const glm::vec2 away = -glm::normalize(glm::vec2(std::cos(a), std::sin(a)));
        double sum = 0, moment = 0;
        for (std::size_t i = 0; i < v.size(); ++i) {
            const double w = 1.0 - v[i].x;
            sum += w;
            moment += w * glm::dot(glm::vec2(points[i].x, points[i].z), away);
        }
        t.push_back(elevation);
        centroid.push_back(moment / sum);
        // Seen from the sun: the ground's shadow is the tree's projection stretched by 1 / sin(elevation).
        darkness.push_back(sum * cellArea * std::sin(elevation * M_PI / 180));
        if (std::getenv("CONIFER_SHADOW_VERBOSE"))
            std::printf("[shadow]   %.3f deg: centroid %.4f m, darkness %.3f m^2, trees per level %zu %zu %zu %zu\n", elevation,
                        centroid.back(), darkness.back(), renderer.stats().treesPerLevel[0], renderer.stats().treesPerLevel[1],
                        renderer.stats().treesPerLevel[2], renderer.stats().treesPerLevel[3]);
    }
    // Least-squares quadratic in the elevation, residuals against it.
    double S[5] = {0, 0, 0, 0, 0}, B[3] = {0, 0, 0};
    for (int k = 0; k < steps; ++k) {
        const double x = t[k] - 40.0;
        double p = 1;
        for (int j = 0; j < 5; ++j, p *= x) S[j] += p;
        B[0] += centroid[k];
        B[1] += centroid[k] * x;
        B[2] += centroid[k] * x * x;
    }
    // Solve the 3x3 normal equations by Cramer's rule.
    auto det3 = [](double a, double b, double c, double d, double e, double f, double g, double h, double i) {
        return a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g);
    };
    const double D = det3(S[0], S[1], S[2], S[1], S[2], S[3], S[2], S[3], S[4]);
    const double c0 = det3(B[0], S[1], S[2], B[1], S[2], S[3], B[2], S[3], S[4]) / D;
    const double c1 = det3(S[0], B[0], S[2], S[1], B[1], S[3], S[2], B[2], S[4]) / D;
    const double c2 = det3(S[0], S[1], B[0], S[1], S[2], B[1], S[2], S[3], B[2]) / D;
    double worst = 0, minDark = 1e30, maxDark = 0;
    for (int k = 0; k < steps; ++k) {
        const double x = t[k] - 40.0;
        worst = std::max(worst, std::abs(centroid[k] - (c0 + c1 * x + c2 * x * x)));
        minDark = std::min(minDark, darkness[k]);
        maxDark = std::max(maxDark, darkness[k]);
    }
    const double travel = std::abs(centroid.back() - centroid.front());
    std::printf("[shadow] sun sweep 39.5..40.5 deg: centroid moves %.4f m (%.2f texels of %.4f m), worst deviation from smooth "
                "%.5f m (%.3f texel), darkness %.3f..%.3f m^2\n",
                travel, travel / texel, texel, worst, worst / texel, minDark, maxDark);
    std::fflush(stdout);
    EXPECT_GT(travel, 2 * texel); // the sweep moves the shadow over several texels
    // Texel crawl would show as jumps of a texel; what is left is the texels' sampling of the
    // casters (level 2's resolved cones here), about a tenth of a texel per step.
    EXPECT_LT(worst, 0.25 * texel);
    double largestStep = 0;
    for (int k = 1; k < steps; ++k) {
        const double step = centroid[k] - centroid[k - 1];
        EXPECT_GT(step * (centroid.back() - centroid.front()), 0.0) << "the shadow moved back at step " << k;
        largestStep = std::max(largestStep, std::abs(step));
    }
    std::printf("[shadow] sun sweep: largest step %.4f m (%.3f texel)\n", largestStep, largestStep / texel);
    EXPECT_LT(largestStep, 0.5 * texel);
    EXPECT_LT((maxDark - minDark) / maxDark, 0.02);
}

// lib/atmosphere.glsl's optical depth against quadrature of its definition, int rho0 exp(-k y) ds.
TEST_F(ShadowGl, AtmosphereOpticalDepthMatchesQuadrature) {
    std::mt19937 rng(15);
    std::uniform_real_distribution<double> u(0, 1);
    std::vector<glm::vec4> e, p, dir;
    for (int i = 0; i < 4000; ++i) {
        const glm::dvec3 E(2000 * u(rng) - 1000, 500 * u(rng) - 50, 2000 * u(rng) - 1000);
        glm::dvec3 P(4000 * u(rng) - 2000, 800 * u(rng) - 100, 4000 * u(rng) - 2000);
        if (i % 10 == 0) P = E + glm::dvec3(300 * u(rng), 1e-3 * u(rng), 100); // nearly level
        const double rho = std::pow(10.0, -4 + 2 * u(rng)), k = (i % 7 == 0) ? 0.0 : std::pow(10.0, -4 + 2.5 * u(rng));
        e.push_back(glm::vec4(glm::vec3(E), float(rho)));
        p.push_back(glm::vec4(glm::vec3(P), float(k)));
        const double az = 2 * M_PI * u(rng), el = 0.02 + 1.5 * u(rng);
        dir.push_back(glm::vec4(std::cos(el) * std::cos(az), std::sin(el), std::cos(el) * std::sin(az), 0));
    }
    gl::GpuEvaluator probe(*shaders_, "probe/atmosphere.frag", 3, 1);
    const auto out = probe.evaluate({e, p, dir})[0];
    double worst = 0, worstSky = 0;
    for (std::size_t i = 0; i < e.size(); ++i) {
        const glm::dvec3 E(e[i]), P(p[i]);
        const double rho = e[i].w, k = p[i].w;
        // Simpson, 2000 intervals.
        const int n = 2000;
        const double s = glm::length(P - E);
        double sum = 0;
        for (int j = 0; j <= n; ++j) {
            const double y = E.y + (P.y - E.y) * j / n;
            sum += (j == 0 || j == n ? 1 : (j % 2 ? 4 : 2)) * rho * std::exp(-k * y);
        }
        const double tau = sum * s / (3 * n);
        worst = std::max(worst, std::abs(out[i].x - tau) / std::max(tau, 1e-6));
        if (k > 0) {
            // To the sky: the same integral to where exp(-k y) has fallen by e^-30.
            const glm::dvec3 d(dir[i]);
            const double len = 30.0 / (k * d.y);
            double sky = 0;
            for (int j = 0; j <= n; ++j) {
                const double tt = len * std::pow(double(j) / n, 2.0), dt = 2 * len * j / (double(n) * n);
                sky += (j == 0 || j == n ? 1 : (j % 2 ? 4 : 2)) * rho * std::exp(-k * (E.y + tt * d.y)) * dt;
            }
            sky /= 3;
            worstSky = std::max(worstSky, std::abs(out[i].y - sky) / std::max(sky, 1e-6));
        }
    }
    std::printf("[atmosphere] optical depth: worst relative error %.2e (segment), %.2e (to the sky), 4000 inputs\n", worst, worstSky);
    EXPECT_LT(worst, 1e-4);
    EXPECT_LT(worstSky, 1e-4);
}

// The C++ struct and glsl/lib/environment.glsl agree (std140 size and offsets, as the driver
// reports them for a program that reads every member).
TEST_F(ShadowGl, EnvironmentUniformsMatchTheGlslBlock) {
    const gl::Program p = shaders_->program({"terrain.vert", "terrain.frag"}, {{"SHADOWS", "1"}, {"ATMOSPHERE", "1"}});
    const GLuint block = glGetUniformBlockIndex(p.id(), "EnvironmentUniforms");
    ASSERT_NE(block, GL_INVALID_INDEX);
    GLint size = 0;
    glGetActiveUniformBlockiv(p.id(), block, GL_UNIFORM_BLOCK_DATA_SIZE, &size);
    EXPECT_EQ(size, static_cast<GLint>(sizeof(render::EnvironmentUniforms)));
    const char* names[] = {"EnvironmentUniforms.sunShadowMatrix[0]", "EnvironmentUniforms.sunShadowParams[0]",
                           "EnvironmentUniforms.atmosphereColor", "EnvironmentUniforms.atmosphereParams"};
    const GLint expected[] = {static_cast<GLint>(offsetof(render::EnvironmentUniforms, sunShadowMatrix)),
                              static_cast<GLint>(offsetof(render::EnvironmentUniforms, sunShadowParams)),
                              static_cast<GLint>(offsetof(render::EnvironmentUniforms, atmosphereColor)),
                              static_cast<GLint>(offsetof(render::EnvironmentUniforms, atmosphereParams))};
    for (int i = 0; i < 4; ++i) {
        GLuint index = GL_INVALID_INDEX;
        glGetUniformIndices(p.id(), 1, &names[i], &index);
        ASSERT_NE(index, GL_INVALID_INDEX) << names[i];
        GLint offset = -1;
        glGetActiveUniformsiv(p.id(), 1, &index, GL_UNIFORM_OFFSET, &offset);
        EXPECT_EQ(offset, expected[i]) << names[i];
    }
}

// The 204-tree stand at auto with shadows, sky occlusion and atmosphere on and off, frames of
// the six renderers interleaved: the sun's map is rendered on the first frame only (a steady
// frame does no shadow-map work: the map does not depend on the camera), a frame without
// shadows renders no map, and each feature changes the picture (shadows and occlusion darken
// it, fog brightens the far relief towards the horizon colour). It also prints the cost side
// by side, the medians of the interleaved frames so that the machine's load falls on all alike
// (a figure, not an assertion: CONIFER_COST_FRAMES=15 for the README's).
TEST_F(ShadowGl, StandSideBySideMapOnceAndCost) {
    const int frames = std::getenv("CONIFER_COST_FRAMES") ? std::atoi(std::getenv("CONIFER_COST_FRAMES")) : 3;
    const auto scenes = scene::defaultAssetsRoot() / "scenes";
    // The stand's shadows scene has all three (sun shadows, sky occlusion, atmosphere).
    const scene::Scene on = scene::loadScene(scenes / "paper_5_2_204_trees_shadows.json");
    ASSERT_TRUE(on.lights.skyOcclusion);
    scene::Scene shadowsOnly = on;
    shadowsOnly.atmosphere.enabled = false;
    shadowsOnly.lights.skyOcclusion = false;
    scene::Scene atmosphereOnly = on;
    atmosphereOnly.lights.suns[0].shadows.enabled = false;
    atmosphereOnly.lights.skyOcclusion = false;
    scene::Scene shadowsOcclusion = on; // the issue's cost bound: shadows and sky occlusion
    shadowsOcclusion.atmosphere.enabled = false;
    scene::Scene occlusionOnly = shadowsOcclusion;
    occlusionOnly.lights.suns[0].shadows.enabled = false;
    const scene::Scene off = scene::loadScene(scenes / "paper_5_2_204_trees.json");
    constexpr int kRenderers = 6;
    const scene::Scene* all[kRenderers] = {&off, &on, &shadowsOnly, &atmosphereOnly, &shadowsOcclusion, &occlusionOnly};
    const char* names[kRenderers] = {"off", "all three", "shadows only", "atmosphere only", "shadows + sky occlusion",
                                     "sky occlusion only"};
    const bool shadowed[kRenderers] = {false, true, true, false, true, false};
    std::vector<std::unique_ptr<render::FrameRenderer>> r;
    for (const scene::Scene* s : all) {
        r.push_back(std::make_unique<render::FrameRenderer>(*shaders_, *s));
        r.back()->setLod(s->lod);
    }
    render::RenderTarget target(320, 180);
    std::vector<double> ms[kRenderers], mapMs;
    double meanLuma[kRenderers] = {0, 0, 0, 0, 0, 0};
    for (int k = 0; k < kRenderers; ++k) {
        r[k]->render(render::sceneCamera(*all[k]), target); // the sun map, once
        EXPECT_EQ(r[k]->stats().shadowMapsRendered, shadowed[k] ? 1u : 0u) << names[k] << ", first frame";
        if (k == 1) mapMs.push_back(r[k]->stats().cpuMs);
        const image::LinearImage img = target.read();
        for (std::size_t i = 0; i < img.rgba.size(); i += 4)
            meanLuma[k] += 0.2126 * img.rgba[i] + 0.7152 * img.rgba[i + 1] + 0.0722 * img.rgba[i + 2];
        meanLuma[k] /= static_cast<double>(img.rgba.size() / 4);
    }
    for (int f = 0; f < frames; ++f)
        for (int k = 0; k < kRenderers; ++k) {
            r[k]->render(render::sceneCamera(*all[k]), target);
            EXPECT_EQ(r[k]->stats().shadowMapsRendered, 0u) << names[k] << ", steady frame " << f;
            ms[k].push_back(r[k]->stats().cpuMs);
        }
    EXPECT_LT(meanLuma[2], meanLuma[0]) << "shadows must darken the stand";
    EXPECT_NE(meanLuma[3], meanLuma[0]) << "the atmosphere must change the picture";
    EXPECT_LT(meanLuma[5], meanLuma[0]) << "sky occlusion must darken the stand";
    double median[kRenderers];
    for (int k = 0; k < kRenderers; ++k) {
        std::sort(ms[k].begin(), ms[k].end());
        median[k] = ms[k][ms[k].size() / 2];
    }
    std::printf("[cost] 204-tree stand, auto, 320x180, %d interleaved frames, medians: off %.1f ms", frames, median[0]);
    for (int k = 1; k < kRenderers; ++k) std::printf(", %s %.1f ms (%+.0f %%)", names[k], median[k], 100 * (median[k] / median[0] - 1));
    std::printf("; the first frame with shadows (the 2048^2 map rendered) %.1f ms\n", mapMs[0]);
}
