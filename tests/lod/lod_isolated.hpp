#pragma once
// Isolated elements for the LOD tests: one twig of `cones` needle cones floating in the sky
// of the LOD test scene, and its coverage and radiance summed over an image. Every view is
// rendered over a black and over a white sky (the sky's ambient light unchanged), so that
// with premultiplied output C + (1 - alpha) B per pixel
//   alpha = 1 - (I_white - I_black),   premultiplied radiance = I_black.
#include "forest/needle_cone.hpp"
#include "forest/twig.hpp"
#include "gl/shader_library.hpp"
#include "render/frame_renderer.hpp"
#include "render/offscreen.hpp"
#include "scene/scene.hpp"
#include "world/world.hpp"

#include "lod_test_scene.hpp"

#include <cmath>
#include <functional>
#include <glm/trigonometric.hpp>
#include <glm/geometric.hpp>
#include <glm/trigonometric.hpp>
#include <string>
#include <utility>

namespace conifer::lodtest {

// Where the element floats: high above the flat ground, which a horizontal view with a
// small field of view never shows.
inline const glm::dvec3 kIsolatedCentre{0, 500, 0};

// A "tree" that is one twig of `cones` cones of these needles (no wood), axis `axis`.
inline forest::TreeModel isolatedTwig(const forest::NeedleParams& p, int cones, glm::dvec3 axis) {
    forest::TreeModel m;
    m.needles = p;
    m.cone = forest::deriveNeedleCone(p, "isolated");
    forest::TwigPlacement t;
    t.axis = glm::normalize(axis);
    // Any reference normal to the axis.
    const glm::dvec3 helper = std::abs(t.axis.y) < 0.9 ? glm::dvec3(0, 1, 0) : glm::dvec3(1, 0, 0);
    t.reference = glm::normalize(glm::cross(helper, t.axis));
    t.coneCount = cones;
    const double length = cones * m.cone.coneSpacingWorld + m.cone.axialReachWorld;
    t.base = kIsolatedCentre - 0.5 * length * t.axis;
    m.twigs = {t};
    const double reach = 0.5 * length + m.cone.params.needleLengthWorld;
    m.bounds = {kIsolatedCentre - glm::dvec3(reach), kIsolatedCentre + glm::dvec3(reach)};
    m.sphereCentre = kIsolatedCentre;
    m.sphereRadiusWorld = reach * std::sqrt(3.0);
    return m;
}
// The same with the test pine's needles, N to a cone.
inline forest::TreeModel isolatedTwig(int needlesPerCone, int cones, glm::dvec3 axis) {
    return isolatedTwig(lodPineNeedles(needlesPerCone), cones, axis);
}

// The eye looks horizontally along -Z (from +Z): the ground, 500 m below, stays out of the
// small field of view. The element's twig axis takes these directions (world space).
inline const glm::dvec3 kDirToEye{0, 0, 1};
struct View {
    const char* name;
    glm::dvec3 axis;
};
inline const View kViews[] = {{"side", {std::cos(glm::radians(20.0)), std::sin(glm::radians(20.0)), 0}},
                              {"oblique", {0.6, 0.3, 0.75}},
                              {"near-axis", {0.1, 0.34, 0.95}},
                              {"away", {0.3, 0.2, -0.9}},
                              {"vertical", {0.05, 1, 0.1}}};

// Summed over an image: coverage (pixels) and premultiplied radiance (luma x pixels).
struct Measure {
    double coverage = 0;
    double radiance = 0;
    double meanRadiance() const { return coverage > 0 ? radiance / coverage : 0; }
};

inline double luma(const float* p) { return 0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2]; }

// `cam` rendered by `r` over a black and over a white sky (`s` is the scene `r` reads: its
// sky is set here), an n x n image at `spp`, summed; the sums divided by scale^2 (an image
// rendered `scale` times finer than the one it stands for).
inline Measure measureOverBlackAndWhite(const gl::ShaderLibrary& shaders, render::FrameRenderer& r, scene::Scene& s,
                                        const render::CameraView& cam, int n, int spp, int scale) {
    render::Supersampler ss(shaders);
    s.lights.skyZenith = s.lights.skyHorizon = glm::vec3(0);
    const image::LinearImage black = ss.render(r, cam, n, n, spp);
    s.lights.skyZenith = s.lights.skyHorizon = glm::vec3(1);
    const image::LinearImage white = ss.render(r, cam, n, n, spp);
    Measure m;
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
            m.coverage += 1.0 - (luma(white.pixel(x, y)) - luma(black.pixel(x, y)));
            m.radiance += luma(black.pixel(x, y));
        }
    m.coverage /= double(scale) * scale;
    m.radiance /= double(scale) * scale;
    return m;
}

// `model` at `level`, seen from `dirToEye` at distance d with the pixel footprint
// `pixelWorld` there, on a size x size image at `spp`; rendered `scale` times finer (and its
// sums divided by scale^2: level 0's thin needles need it, supersampling leaves too few hits).
// `edit` changes the scene (lights, materials, lod) before the world is built.
inline Measure measureIsolated(const gl::ShaderLibrary& shaders, const forest::TreeModel& model, int level,
                               glm::dvec3 dirToEye, double d, double pixelWorld, int size, int spp, int scale,
                               render::FrameStats* stats = nullptr,
                               const std::function<void(scene::Scene&)>& edit = {}) {
    scene::Scene s = scene::parseScene(lodPineScene(""), "isolated.json", CONIFER_TEST_SCENES "/../grammars");
    if (edit) edit(s);
    world::World w = world::buildWorld(s);
    world::Prototype proto;
    proto.name = "isolated";
    proto.model = model;
    proto.needle = s.prototypes[0].needle;
    proto.bark = s.prototypes[0].bark;
    w.prototypes = {proto};
    w.instances = {forest::TreeInstance{}};
    render::FrameRenderer r(shaders, s, std::move(w));
    scene::LodSettings lod = s.lod;
    lod.level = std::to_string(level);
    r.setLod(lod);
    const glm::vec3 target(kIsolatedCentre);
    const glm::vec3 eye = target + static_cast<float>(d) * glm::normalize(glm::vec3(dirToEye));
    const float fov = 2.0f * glm::degrees(std::atan(0.5f * static_cast<float>(pixelWorld / d) * size));
    // Near plane at d/2: depth steps far below the needle radius at the element (with
    // near = 0.05 m a 24-bit buffer's step was 4 mm > r and level 0 z-fought, 30 % dark).
    const render::CameraView cam{eye, target, fov, static_cast<float>(0.5 * d), static_cast<float>(2 * d)};
    const Measure m = measureOverBlackAndWhite(shaders, r, s, cam, size * scale, spp, scale);
    if (stats) *stats = r.stats();
    return m;
}

} // namespace conifer::lodtest
