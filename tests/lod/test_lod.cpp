// Level of detail: the level rule and the culling on the CPU; through a headless GL context,
// every level against the supersampled level-0 reference at a distance where it is used,
// the image difference of the two levels at each switch distance, the bucket order against
// the exact order, culling of a forest behind the camera, and no NaN/Inf in any render.
// The measured figures are printed ("[lod] ...") and copied into docs/lod.md.
#include "tree_signal.hpp"
#include "core/error.hpp"
#include "gl/shader_library.hpp"
#include "image/image_diff.hpp"
#include "platform/gl_context.hpp"
#include "render/frame_renderer.hpp"
#include "render/lod.hpp"
#include "render/offscreen.hpp"
#include "forest/twig.hpp"
#include "scene/scene.hpp"
#include "world/world.hpp"

#include "lod_test_scene.hpp"
#include "support/gl_suite.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <numeric>
#include <random>

#include <cmath>
#include <utility>
#include <vector>
#include <cstdio>
#include <glm/geometric.hpp>
#include <glm/trigonometric.hpp>

using namespace conifer;

// --- CPU ---------------------------------------------------------------------------------

TEST(LodCpu, LevelsByDistanceWithFadeBands) {
    const render::LodLimits lim{100, 300};
    EXPECT_EQ(render::chooseLevel(10, lim, 0.1).nearLevel, 1);
    EXPECT_EQ(render::chooseLevel(10, lim, 0.1).weightFar, 0.0f);
    // Band of lim1: [90, 100): the far level's weight rises linearly from 0 to 1.
    const render::LodChoice mid = render::chooseLevel(95, lim, 0.1);
    EXPECT_EQ(mid.nearLevel, 1);
    EXPECT_EQ(mid.farLevel, 2);
    EXPECT_NEAR(mid.weightFar, 0.5, 1e-6);
    EXPECT_NEAR(render::chooseLevel(99.999, lim, 0.1).weightFar, 0.9999, 1e-5);
    EXPECT_EQ(render::chooseLevel(100, lim, 0.1).nearLevel, 2);
    EXPECT_EQ(render::chooseLevel(100, lim, 0.1).weightFar, 0.0f);
    EXPECT_EQ(render::chooseLevel(200, lim, 0.1).nearLevel, 2);
    const render::LodChoice mid2 = render::chooseLevel(285, lim, 0.1);
    EXPECT_EQ(mid2.farLevel, 3);
    EXPECT_NEAR(mid2.weightFar, 0.5, 1e-6);
    EXPECT_EQ(render::chooseLevel(300, lim, 0.1).nearLevel, 3);
    EXPECT_EQ(render::chooseLevel(1e6, lim, 0.1).nearLevel, 3);
    // No band: a hard switch.
    EXPECT_EQ(render::chooseLevel(99.9, lim, 0).weightFar, 0.0f);
    EXPECT_EQ(render::chooseLevel(99.9, lim, 0).nearLevel, 1);
}

TEST(LodCpu, DefaultLimitsFollowTheNeedleAndTheTwig) {
    forest::TreeModel tree;
    tree.cone.rimRadiusWorld = 0.1;
    tree.cone.coneSpacingWorld = 0.05;
    tree.cone.params.needleRadiusWorld = 0.001;
    forest::TwigPlacement t;
    t.coneCount = 8;
    tree.twigs = {t, t};
    const double pixel = 1e-4;
    const render::LodLimits l = render::defaultLodLimits(tree, pixel);
    // At lim1 a needle (2r = 2 mm) is kLevel1NeedlePixels wide (tests/lod/test_lod_limits:
    // level 2 within the error target and cheaper below that); at lim2 the twig (8 x 0.05 m) is
    // kLevel3TwigPixels long (at a pixel level 3 was slower and less accurate than level 2).
    EXPECT_NEAR(l.lim1World * pixel / 0.002, 1.0 / render::kLevel1NeedlePixels, 1e-12);
    EXPECT_NEAR(l.lim2World * pixel / 0.4, 1.0 / render::kLevel3TwigPixels, 1e-12);
    // Twice the resolution (half the pixel angle): twice the distances.
    EXPECT_NEAR(render::defaultLodLimits(tree, pixel / 2).lim1World, 2 * l.lim1World, 1e-9);
    scene::LodSettings s;
    s.lim1World = 50;
    const render::LodLimits o = render::resolveLodLimits(s, tree, pixel);
    EXPECT_EQ(o.lim1World, 50);
    EXPECT_NEAR(o.lim2World, 0.4 / (render::kLevel3TwigPixels * pixel), 1e-9);
    s.lim1World = 20000; // beyond the derived lim2: lim2 follows
    EXPECT_EQ(render::resolveLodLimits(s, tree, pixel).lim2World, 20000);
    // Needles so thick that lim1 would pass lim2: lim1 stops at lim2 (no level 1 beyond level 3).
    tree.cone.params.needleRadiusWorld = 0.5;
    const render::LodLimits thick = render::defaultLodLimits(tree, pixel);
    EXPECT_EQ(thick.lim1World, thick.lim2World);
}

TEST(LodCpu, ParseLevel) {
    EXPECT_EQ(render::parseLodLevel("auto", "x"), render::kLodLevelAuto);
    EXPECT_EQ(render::parseLodLevel("3", "x"), 3);
    EXPECT_EQ(render::parseLodLevel("4", "x"), 4); // level 4: tests/lod/test_lod_tree.cpp
    EXPECT_THROW(render::parseLodLevel("5", "--level"), InputError);
    EXPECT_THROW(render::parseLodLevel("", "--level"), InputError);
}

TEST(LodCpu, FrustumCullsSpheresOutside) {
    const render::CameraView cam{{0, 0, 10}, {0, 0, 0}, 60, 0.1f, 1000};
    const render::CameraMatrices m = render::cameraMatrices(cam, 100, 100);
    const render::Frustum f = render::frustumOf(m.viewProjection);
    EXPECT_TRUE(render::sphereInFrustum(f, {0, 0, 0}, 1));
    EXPECT_FALSE(render::sphereInFrustum(f, {0, 0, 20}, 1));   // behind the eye
    EXPECT_TRUE(render::sphereInFrustum(f, {0, 0, 11}, 1.5f));  // straddles the eye plane
    EXPECT_FALSE(render::sphereInFrustum(f, {100, 0, 0}, 1));  // far to the side
    // Just beyond the edge of a 60° view at distance 10: tan 30° x 10 = 5.77.
    EXPECT_FALSE(render::sphereInFrustum(f, {6.9f, 0, 0}, 0.5f));
    EXPECT_TRUE(render::sphereInFrustum(f, {6.2f, 0, 0}, 0.5f));
    EXPECT_FALSE(render::sphereInFrustum(f, {0, 0, -2000}, 1)); // beyond far
}

TEST(LodCpu, BucketOrderIsBackToFront) {
    std::vector<glm::vec3> pts = {{0, 0, 0}, {0, 0, -5}, {0, 0, 3}, {1, 0, -5}};
    const auto order = render::backToFrontOrder(pts, {0, 0, -1}); // looking down -Z
    ASSERT_EQ(order.size(), 4u);
    EXPECT_EQ(order[0], 1u); // z = -5 first (farthest), tie broken by index
    EXPECT_EQ(order[1], 3u);
    EXPECT_EQ(order[2], 0u);
    EXPECT_EQ(order[3], 2u);
    // Each bucket is its own nearest bucket.
    const auto& dirs = render::orderBucketDirections();
    for (int i = 0; i < render::kOrderBuckets; ++i) EXPECT_EQ(render::orderBucket(dirs[i]), i);
}

// The counting sort against its definition (render/lod.hpp): a permutation in which no item
// comes before one more than a bin width deeper, equal depths in index order, and, where the
// depths are further apart than a bin, the stable sort by decreasing depth itself. Random
// points with repeated coordinates (ties), -0.0f and wide exponents, in every bucket direction
// and an oblique one.
TEST(LodCpu, BackToFrontOrderIsTheDepthSortToABin) {
    std::mt19937 rng(13);
    std::uniform_real_distribution<float> u(-40.0f, 40.0f);
    std::uniform_int_distribution<int> pick(0, 9);
    std::vector<glm::vec3> pts;
    for (int i = 0; i < 20000; ++i) {
        const int k = pick(rng);
        if (k == 0) pts.push_back({0.0f, -0.0f, 0.0f});
        else if (k < 3) pts.push_back(glm::vec3(static_cast<float>(pick(rng) - 5))); // many equal depths
        else pts.push_back({u(rng), u(rng) * 1e-3f, u(rng) * 10.0f});
    }
    std::vector<glm::vec3> dirs(render::orderBucketDirections().begin(), render::orderBucketDirections().end());
    dirs.push_back(glm::normalize(glm::vec3(0.3f, -0.7f, 0.2f)));
    for (const glm::vec3& d : dirs) {
        const std::vector<std::uint32_t> order = render::backToFrontOrder(pts, d);
        ASSERT_EQ(order.size(), pts.size());
        std::vector<float> depth(pts.size());
        float lo = 1e30f, hi = -1e30f;
        for (std::size_t i = 0; i < pts.size(); ++i) {
            depth[i] = glm::dot(pts[i], d);
            lo = std::min(lo, depth[i]);
            hi = std::max(hi, depth[i]);
        }
        const double bin = (static_cast<double>(hi) - lo) / (render::kBackToFrontBins - 1);
        std::vector<char> seen(pts.size(), 0);
        float nearestSoFar = 1e30f; // no later item deeper than an earlier one by more than a bin
        for (std::size_t k = 0; k < order.size(); ++k) {
            ASSERT_LT(order[k], pts.size());
            ASSERT_FALSE(seen[order[k]]) << "index " << order[k] << " twice";
            seen[order[k]] = 1;
            const float z = depth[order[k]];
            if (k > 0) {
                const float prev = depth[order[k - 1]];
                ASSERT_LE(z, prev + bin * 1.001) << "position " << k;
                if (z == prev) {
                    ASSERT_LT(order[k - 1], order[k]) << "equal depths out of index order at " << k;
                }
            }
            ASSERT_LE(z, nearestSoFar + bin * 1.001) << "position " << k;
            nearestSoFar = std::min(nearestSoFar, z);
        }
    }
    // Depths on a coarse grid (further apart than a bin): exactly the stable sort.
    std::vector<glm::vec3> grid;
    for (int i = 0; i < 5000; ++i) grid.push_back({static_cast<float>(pick(rng) * 100 + i % 37), 0.0f, 0.0f});
    std::vector<std::uint32_t> expected(grid.size());
    std::iota(expected.begin(), expected.end(), 0u);
    std::stable_sort(expected.begin(), expected.end(), [&](std::uint32_t a, std::uint32_t b) { return grid[a].x > grid[b].x; });
    EXPECT_EQ(render::backToFrontOrder(grid, {1, 0, 0}), expected);
}

// The cone-union table against brute force: N = 1 is one needle's own area (Eq 5 with caps);
// N = 16 against a grid of orthographic rays tested exactly against each capped cylinder.
namespace {
bool rayHitsCappedCylinder(glm::dvec3 origin, glm::dvec3 dir, glm::dvec3 axis, double r, double l) {
    // Axial slab 0 <= a.x <= l and radial |x - (a.x) a| <= r along origin + t dir.
    const double ca = glm::dot(dir, axis), oa = glm::dot(origin, axis);
    const glm::dvec3 dp = dir - ca * axis, op = origin - oa * axis;
    double t0 = -1e30, t1 = 1e30;
    if (std::abs(ca) > 1e-12) {
        double a0 = (0 - oa) / ca, a1 = (l - oa) / ca;
        if (a0 > a1) std::swap(a0, a1);
        t0 = a0;
        t1 = a1;
    } else if (oa < 0 || oa > l) {
        return false;
    }
    const double A = glm::dot(dp, dp), B = 2 * glm::dot(dp, op), C = glm::dot(op, op) - r * r;
    if (A < 1e-18) return C <= 0 && t0 <= t1;
    const double disc = B * B - 4 * A * C;
    if (disc < 0) return false;
    const double q = std::sqrt(disc);
    return std::max(t0, (-B - q) / (2 * A)) <= std::min(t1, (-B + q) / (2 * A));
}
} // namespace

TEST(LodCpu, ConeUnionMatchesBruteForce) {
    forest::NeedleParams np = lodPineNeedles(1);
    for (double c : {-0.9, -0.3, 0.0, 0.5, 0.99}) {
        // The needle a = (sin phi cos roll, sin phi sin roll, cos phi), V = (sqrt(1 - c^2), 0, c).
        const double roll = 0.3, s = std::sqrt(1 - c * c);
        const glm::dvec3 a(std::sin(np.needleAngleRad) * std::cos(roll), std::sin(np.needleAngleRad) * std::sin(roll),
                           std::cos(np.needleAngleRad));
        const glm::dvec3 V(s, 0, c);
        const double exact = 2 * np.needleRadiusWorld * np.needleLengthWorld * glm::length(glm::cross(a, V)) +
                             M_PI * np.needleRadiusWorld * np.needleRadiusWorld * std::abs(glm::dot(a, V));
        // 32-gon outlines (width within 0.25 %) and 512 rows.
        const double ratio = render::coneUnionArea(np, c, roll, 512) / exact;
        std::printf("[lod] one needle, cos(phi_V) %.2f: scanline union / Eq 5 with caps %.5f\n", c, ratio);
        EXPECT_NEAR(ratio, 1.0, 3e-3) << c;
    }
    np.needlesPerCone = 16;
    for (double c : {0.0, 0.4, -0.7}) {
        const double s = std::sqrt(1 - c * c), roll = 0.05;
        const glm::dvec3 V(s, 0, c), sx(0, 1, 0), sy(c, 0, -s);
        const double table = render::coneUnionArea(np, c, roll, 512);
        // Brute force: a G x G grid of rays along -V over [-l, l]^2 on the screen plane.
        const int G = 700;
        const double L = np.needleLengthWorld, cell = 2 * L / G;
        long hits = 0;
        std::vector<glm::dvec3> axes;
        for (int j = 0; j < 16; ++j) {
            const double th = 2 * M_PI * j / 16 + roll;
            axes.push_back({std::sin(np.needleAngleRad) * std::cos(th), std::sin(np.needleAngleRad) * std::sin(th),
                            std::cos(np.needleAngleRad)});
        }
        for (int y = 0; y < G; ++y)
            for (int x = 0; x < G; ++x) {
                const glm::dvec3 o = (-L + (x + 0.5) * cell) * sx + (-L + (y + 0.5) * cell) * sy + 2.0 * V;
                for (const glm::dvec3& a : axes)
                    if (rayHitsCappedCylinder(o, -V, a, np.needleRadiusWorld, L)) {
                        ++hits;
                        break;
                    }
            }
        const double brute = hits * cell * cell;
        double sum = 0;
        for (const glm::dvec3& a : axes)
            sum += 2 * np.needleRadiusWorld * L * glm::length(glm::cross(a, V)) +
                   M_PI * np.needleRadiusWorld * np.needleRadiusWorld * std::abs(glm::dot(a, V));
        std::printf("[lod] cone union cos(phi_V) %.1f: scanline %.6f, brute force %.6f m^2 (%+.2f %%), sum of needles "
                    "%.6f (union/sum %.3f)\n", c, table, brute, 100 * (table / brute - 1), sum, table / sum);
        // Grid of 1 mm cells over 7 mm wide needles: the brute force's own error is ~0.5 %.
        EXPECT_NEAR(table / brute, 1.0, 0.01) << c;
        EXPECT_LT(table, sum);
    }
    // The table is the roll average per unit N r l, and within [0, sum].
    const auto t = render::coneUnionTable(np, 256, 2);
    for (float v : t) {
        EXPECT_GT(v, 0.0f);
        EXPECT_LT(v, 2.0f + M_PI * 0.01f + 1e-3f);
    }
}

// The twig overlap table (render::twigOverlapTable): the exact union of a twig's needles
// against a brute-force ray grid, and the table's fraction (1 + (n - 1) m) / n against the
// exact union of whole twigs it was not fitted on (n = 8 and 40 cones, three spacings).
TEST(LodCpu, TwigOverlapMatchesBruteForce) {
    const forest::NeedleParams np = lodPineNeedles(16);
    const forest::NeedleCone cone = forest::deriveNeedleCone(np, "test");
    const double dh = cone.coneSpacingWorld; // 2 pi R / N = 0.097 m
    {
        const double c = 0.3, s = std::sqrt(1 - c * c), roll = 0.1;
        const double scan = render::twigUnionArea(np, 3, dh, c, roll, 512);
        forest::TwigPlacement twig;
        twig.axis = glm::dvec3(0, 0, 1);
        twig.reference = glm::dvec3(std::cos(roll), std::sin(roll), 0);
        twig.coneCount = 3;
        twig.coneSpacingWorld = dh;
        const std::vector<forest::Needle> needles = forest::twigNeedles(cone, twig);
        const glm::dvec3 V(s, 0, c), sx(0, 1, 0), sy(c, 0, -s);
        // Screen window [-l, l] x [-l, 3 dh + l] around the twig, 1 mm cells.
        const double L = np.needleLengthWorld, cell = 0.001;
        const int gx = static_cast<int>(2 * L / cell), gy = static_cast<int>((2 * L + 3 * dh) / cell);
        long hits = 0;
        for (int y = 0; y < gy; ++y)
            for (int x = 0; x < gx; ++x) {
                const glm::dvec3 o = (-L + (x + 0.5) * cell) * sx + (-L - 3 * dh + (y + 0.5) * cell) * sy + 2.0 * V;
                for (const forest::Needle& n : needles)
                    if (rayHitsCappedCylinder(o - n.base, -V, n.direction, n.radiusWorld, n.lengthWorld)) {
                        ++hits;
                        break;
                    }
            }
        const double brute = hits * cell * cell;
        std::printf("[lod] twig of 3 cones, cos(phi_V) %.1f: scanline %.6f, brute force %.6f m^2 (%+.2f %%)\n", c, scan,
                    brute, 100 * (scan / brute - 1));
        EXPECT_NEAR(scan / brute, 1.0, 0.01);
    }
    const auto t0 = std::chrono::steady_clock::now();
    const render::TwigOverlapTable table = render::twigOverlapTable(np);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    std::printf("[lod] twig overlap table: %d x %d entries in %.0f ms\n", render::kTwigOverlapViews,
                render::kTwigOverlapSpacings, ms);
    // Built once per prototype at start-up; measured 460 ms here (95 ms before the far cone
    // count F_j and the rows below dh/l = 0.05). Printed, not asserted: tests assert
    // correctness, and a sanitizer build takes 10x as long.
    double worst = 0, worstOffAxis = 0;
    for (const auto& [n, spacing] : {std::pair{8, dh}, std::pair{8, 0.5 * dh}, std::pair{40, 0.25 * dh}}) {
        for (double c : {-0.8, -0.2, 0.1, 0.55, 0.9}) {
            double exact = 0, sum = 0;
            for (double roll : {0.07, 0.31}) {
                exact += render::twigUnionArea(np, n, spacing, c, roll, 512);
                sum += n * render::coneUnionArea(np, c, roll, 512);
            }
            const double fraction = render::twigUnionFraction(table, np, n, spacing, c);
            std::printf("[lod] twig of %d cones, dh %.3f m, cos(phi_V) %+.1f: union / sum of cones %.3f exact, %.3f "
                        "table (%+.1f %%)\n", n, spacing, c, exact / sum, fraction, 100 * (fraction / (exact / sum) - 1));
            worst = std::max(worst, std::abs(fraction / (exact / sum) - 1));
            if (std::abs(c) < 0.7) worstOffAxis = std::max(worstOffAxis, std::abs(fraction / (exact / sum) - 1));
            EXPECT_LT(exact, sum);
        }
    }
    std::printf("[lod] twig overlap: table vs exact union, worst %.1f %% (%.1f %% for |cos(phi_V)| < 0.7)\n",
                100 * worst, 100 * worstOffAxis);
    // Measured 2.5 % off-axis, 2.7 % in all (with A(M_j), A(F_j) and the marginal at F_j; it was
    // 7.4 % and 22.1 % at cos(phi_V) 0.9 on the 40-cone twig with A(M_j) and A(M_j + 4) only: near
    // the axis the cones overlap in projection over l / (dh s_v) cones, far beyond M_j).
    EXPECT_LT(worstOffAxis, 0.04);
    EXPECT_LT(worst, 0.05);
}

// --- GL ------------------------------------------------------------------------------------

namespace {

std::string pineScene(const std::string& trees) { return lodPineScene(trees); }

constexpr float kTreeHeight = 12.0f; // the pine's wood height (world reports it)

class LodGl : public conifer::testing::GlSuite {
protected:

    scene::Scene scene(const std::string& trees = R"({ "prototype": "simple_pine", "position": [0, 0], "rotation": 20 })") {
        return scene::parseScene(pineScene(trees), "lod_test.json", CONIFER_TEST_SCENES "/../grammars");
    }

    // The tree seen horizontally from distance d, image w x h, vertical fov `fovDeg`.
    static render::CameraView view(float d, float fovDeg) {
        return {{0, 0.5f * kTreeHeight, d}, {0, 0.5f * kTreeHeight, 0}, fovDeg, 0.5f, 20000};
    }

    image::LinearImage render(render::FrameRenderer& r, const render::CameraView& cam, int w, int h, int spp) {
        render::Supersampler ss(*shaders_);
        return ss.render(r, cam, w, h, spp);
    }

    image::LinearImage renderLevel(const scene::Scene& s, const std::string& level, const render::CameraView& cam,
                                   int w, int h, int spp, render::FrameStats* stats = nullptr, bool exact = false) {
        render::FrameRenderer r(*shaders_, s);
        scene::LodSettings lod = s.lod;
        lod.level = level;
        r.setLod(lod);
        r.setExactOrder(exact);
        image::LinearImage img = render(r, cam, w, h, spp);
        if (stats) *stats = r.stats();
        return img;
    }
};

// The tree's own contribution: sum over pixels of |image - background| (luma), and the
// relative error of `a`'s against `ref`'s: the error of the tree's integrated colour.
using lodtest::treeSignal; // tests/lod/tree_signal.hpp

bool allFinite(const image::LinearImage& img) {
    for (float v : img.rgba)
        if (!std::isfinite(v)) return false;
    return true;
}

image::DiffResult compare(const image::LinearImage& a, const image::LinearImage& b) {
    return image::diffImages(a, b, image::DiffThresholds{1.0f, 100.0f, 1e30f});
}

} // namespace

// Each level against the level-0 reference (64 jittered samples), both at 4 spp, at a pixel
// footprint where that level is used: level 1 with cones 2.2 px wide (tree 56 px tall),
// level 2 with cones 0.9 px (tree 22 px), level 3 with twigs 0.9 px (tree 5.6 px). The
// distance is 60 m in all three; the field of view sets the footprint.
TEST_F(LodGl, EachLevelMatchesTheReferenceWhereItIsUsed) {
    const scene::Scene s = scene();
    const scene::Scene empty = scene::parseScene(pineScene(""), "lod_empty.json", CONIFER_TEST_SCENES "/../grammars");
    struct Case { int level; int size; double maxRelSignal; double minPsnr; double minSsim; };
    // Thresholds: just above the measured figures (docs/lod.md, docs/lod-accuracy.md): tree
    // signal +4.5 %, -8.6 %, -4.1 %; PSNR 31.1, 27.2, 31.2 dB; SSIM 0.985, 0.949, 0.983.
    // Before (+15.9 %, +31.4 %, +41.5 %) levels 2 and 3 were mostly the background's 4 spp
    // against the reference's 64 spp at the horizon (fixed below) and level 3's self-shadowed
    // twig medium, 15-30 % darker per covered area than the unshadowed needles (fixed in
    // lod/twig_strip.frag); then the twig overlap table's far cone count (+2.7 % -> -1.2 %,
    // +13.5 % -> +8.6 %). Level 1's needle strips of a twig blended as independent layers
    // over-covered (+14.5 %, PSNR 29.8 dB) until the strip overlap table
    // (render::stripOverlapTable): +4.3 %, 31.2 dB. What is left is coverage at levels 2-3,
    // which blend twigs that sit together in a whorl as independent layers
    // (tests/lod/test_lod_tree_error). With the crown overlap table (render/crown_overlap.hpp)
    // level 3 is -4.1 % (was +7.3 %) and level 2 -8.6 % (was -1.8 %): level 2's coverage went
    // from +2 ... +4 % to -1 ... -4 % of the needles' (test_lod_tree_error, floating tree), which
    // no longer hides its cones' +3 % light per covered area (a brighter tree against the sky
    // lowers the signal); 9 % until the cones' light is right too.
    const Case cases[] = {{1, 64, 0.05, 30.9, 0.983}, {2, 24, 0.09, 27.0, 0.948}, {3, 8, 0.05, 30.8, 0.980}};
    for (const Case& c : cases) {
        const float d = 60;
        const float fov = 2.0f * glm::degrees(std::atan(0.5f * 1.15f * kTreeHeight / d));
        const render::CameraView cam = view(d, fov);
        const image::LinearImage ref = renderLevel(s, "0", cam, c.size, c.size, 64);
        // Each image's background at that image's own samples: the horizon row behind the
        // tree's lower half (sky 0.76 over ground 0.19 in luma) is sampled differently at 64
        // and 4 spp, and against a 4-spp background that difference alone was +2.1 of the
        // reference's -15.0 signal at 24x24 (level 2 "+31.4 %" of which +26 points were this;
        // tests/lod/test_lod_tree_error, docs/lod-accuracy.md).
        const image::LinearImage bgRef = renderLevel(empty, "0", cam, c.size, c.size, 64);
        const image::LinearImage bg = renderLevel(empty, "0", cam, c.size, c.size, 4);
        render::FrameStats st;
        const image::LinearImage img = renderLevel(s, std::to_string(c.level), cam, c.size, c.size, 4, &st);
        const image::DiffResult diff = compare(ref, img);
        const double rel = treeSignal(img, bg) / treeSignal(ref, bgRef) - 1.0;
        std::printf("[lod] level %d (%dx%d, cone %.2f px): tree signal %+.1f %%, RMSE %.4f, PSNR %.1f dB, SSIM %.3f, "
                    "proxies %zu, draws %zu\n", c.level, c.size, c.size,
                    2 * 0.35 * std::sin(0.785398) / (d * 2 * std::tan(glm::radians(fov) / 2) / c.size),
                    100 * rel, diff.rmse, diff.psnrDb, diff.ssim, st.proxiesDrawn, st.treeDrawCalls);
        EXPECT_TRUE(allFinite(img));
        EXPECT_LT(std::abs(rel), c.maxRelSignal) << "level " << c.level;
        EXPECT_GT(diff.psnrDb, c.minPsnr) << "level " << c.level;
        EXPECT_GT(diff.ssim, c.minSsim) << "level " << c.level;
        EXPECT_EQ(st.treesPerLevel[c.level], 1u);
    }
}

// At each switch distance (default limits) the two levels of the tree differ little, and
// auto rendering is continuous across the limit (the fade ends on the far level).
TEST_F(LodGl, TransitionsAtLim1AndLim2AreSmall) {
    const scene::Scene s = scene();
    const int size = 32;
    const float fov = 12.4f;
    const float pixelAngle = 2.0f * std::tan(glm::radians(fov) / 2) / size;
    const world::World w = world::buildWorld(s);
    const render::LodLimits lim = render::defaultLodLimits(w.prototypes[0].model, pixelAngle);
    struct Case { double d; const char* nearL; const char* farL; double maxRmse; };
    // Thresholds: the measured RMSE (0.0235 at lim1, 0.0114 at lim2; docs/lod.md) plus ~30 %:
    // at 32x32 a difference of 0.025 is under 1/40 of the sky's radiance, and the fade band
    // spreads it over 15 % of the distance.
    // With the twig overlap table (docs/lod.md): 1->2 0.0348, 0.0388 with its far cone count
    // (level 2 follows the explicit twig's union more closely, level 1 still over-covers twigs
    // by 12-25 %), asserted 0.04; 2->3 0.0021 with level 3 unshadowed (0.0026 before), asserted
    // 0.003.
    // lim1 moved to where a needle is 0.4 px wide (was: a cone 1 px; tests/lod/test_lod_limits):
    // 2.6 m here, where the 32 px image holds 0.29 m of needles, every pixel tree, so the same
    // per-pixel difference weighs over the whole image: measured 0.0556 (PSNR 25.1 dB),
    // asserted 0.065; level 1 and 2 against level 0 there: test_lod_limits (0.23 / 0.28).
    const Case cases[] = {{lim.lim1World, "1", "2", 0.065}, {lim.lim2World, "2", "3", 0.003}};
    for (const Case& c : cases) {
        const render::CameraView cam = view(static_cast<float>(c.d), fov);
        const image::LinearImage a = renderLevel(s, c.nearL, cam, size, size, 4);
        const image::LinearImage b = renderLevel(s, c.farL, cam, size, size, 4);
        const image::DiffResult levels = compare(a, b);
        const image::LinearImage before = renderLevel(s, "auto", view(static_cast<float>(c.d * 0.9995), fov), size, size, 4);
        const image::LinearImage after = renderLevel(s, "auto", view(static_cast<float>(c.d * 1.0005), fov), size, size, 4);
        const image::DiffResult across = compare(before, after);
        std::printf("[lod] switch %s->%s at %.1f m: levels differ RMSE %.4f (PSNR %.1f dB, SSIM %.3f, max %.3f); "
                    "auto across the limit RMSE %.5f\n", c.nearL, c.farL, c.d, levels.rmse, levels.psnrDb,
                    levels.ssim, levels.maxAbs, across.rmse);
        EXPECT_LT(levels.rmse, c.maxRmse);
        // Across the limit only the 0.1 % change of distance remains.
        EXPECT_LT(across.rmse, 0.002);
    }
}

// The per-view-direction bucket orders against the exact per-item order of this very view.
TEST_F(LodGl, BucketOrderIsCloseToExactOrder) {
    const scene::Scene s = scene();
    const float d = 60;
    const float fov = 2.0f * glm::degrees(std::atan(0.5f * 1.15f * kTreeHeight / d));
    // From above at 35°: no bucket axis points exactly along the view.
    render::CameraView cam = view(d, fov);
    cam.eye = {0.6f * d * 0.57f, 0.5f * kTreeHeight + 0.57f * d, 0.8f * d * 0.82f};
    const struct { const char* level; int size; } cases[] = {{"1", 64}, {"2", 24}, {"3", 8}};
    for (const auto& c : cases) {
        const image::LinearImage bucket = renderLevel(s, c.level, cam, c.size, c.size, 1);
        const image::LinearImage exact = renderLevel(s, c.level, cam, c.size, c.size, 1, nullptr, true);
        const image::DiffResult diff = compare(bucket, exact);
        std::printf("[lod] order level %s: bucket vs exact RMSE %.5f, max %.4f, PSNR %.1f dB\n", c.level, diff.rmse,
                    diff.maxAbs, diff.psnrDb);
        EXPECT_LT(diff.rmse, 0.01) << c.level;
    }
}

// The bark's colour by height (scene key "bark_upper", lib/bark.glsl) at every level that
// draws wood: a step from red to blue bark at half the tree's height, seen horizontally from
// that height, so that the step is the image's middle row at every depth. Against the same
// tree with one red bark: no pixel of the lower half changes, the upper half's wood turns
// bluer (and less red) at levels 0-3; level 4 takes the wood's mean colour everywhere.
TEST_F(LodGl, BarkColourChangesAtItsHeightAtEveryLevel) {
    scene::Scene red = scene();
    red.prototypes[0].bark.diffuse = {0.5f, 0.02f, 0.02f};
    red.prototypes[0].needle.diffuse = {0.0f, 0.05f, 0.0f};
    const double woodHeight = world::buildWorld(red).prototypes[0].woodHeightWorld;
    scene::Scene twoColour = red;
    twoColour.prototypes[0].barkUpper = scene::TreePrototype::BarkUpper{{0.02f, 0.02f, 0.5f}, 0.5, 0.5};
    const float d = 30, h = static_cast<float>(0.5 * woodHeight);
    const render::CameraView cam{{0, h, d}, {0, h, 0}, 2.0f * glm::degrees(std::atan(0.55f * 2 * h / d)), 0.5f, 20000};
    const int w = 96, rows = 96, mid = rows / 2, margin = 2;
    for (const char* level : {"0", "1", "2", "3", "4"}) {
        const image::LinearImage a = renderLevel(red, level, cam, w, rows, 1);
        const image::LinearImage b = renderLevel(twoColour, level, cam, w, rows, 1);
        double lowerMax = 0, upperBlue = 0, upperRed = 0;
        int upperChanged = 0, lowerChanged = 0;
        for (int y = 0; y < rows; ++y)
            for (int x = 0; x < w; ++x) {
                const float *pa = a.pixel(x, y), *pb = b.pixel(x, y);
                const double dr = pb[0] - pa[0], db = pb[2] - pa[2];
                const bool changed = std::max(std::abs(dr), std::abs(db)) > 1e-4;
                if (y > mid + margin) { // below the step
                    lowerMax = std::max({lowerMax, std::abs(dr), std::abs(db)});
                    lowerChanged += changed;
                } else if (y < mid - margin && changed) {
                    ++upperChanged;
                    upperBlue += db;
                    upperRed += dr;
                }
            }
        std::printf("[lod] bark by height, level %s: upper half %d pixels changed (sum dB %+.3f, dR %+.3f), lower "
                    "half %d (max %.5f)\n", level, upperChanged, upperBlue, upperRed, lowerChanged, lowerMax);
        EXPECT_GT(upperChanged, 20) << "level " << level;
        EXPECT_GT(upperBlue, 0.0) << "level " << level;
        EXPECT_LT(upperRed, 0.0) << "level " << level;
        if (std::string(level) == "4") {
            EXPECT_GT(lowerChanged, 0) << "level 4's one mean colour"; // both halves
        } else {
            EXPECT_LT(lowerMax, 1e-4) << "level " << level;
        }
    }
}

// A camera that looks away from the forest draws no tree: all are culled and the image is
// the same as without trees.
TEST_F(LodGl, LookingAwayCullsEveryTree) {
    scene::Scene s = scene::loadScene(CONIFER_TEST_SCENES "/paper_5_2_36_trees.json");
    render::FrameRenderer r(*shaders_, s);
    r.setLod(s.lod); // the scene's: auto
    const render::CameraView away{{0, 200, 400}, {0, 260, 900}, 45, 0.1f, 5000};
    render::RenderTarget target(64, 36);
    r.render(away, target);
    EXPECT_EQ(r.stats().treesCulled, 36u);
    EXPECT_EQ(r.stats().proxiesDrawn, 0u);
    // And the default view culls none of the trees it shows, draws them all.
    r.render(render::sceneCamera(s), target);
    EXPECT_EQ(r.stats().treesCulled + r.stats().trees, 36u);
    EXPECT_GT(r.stats().trees, 0u);
}

// Float renders of the golden scenes (tests/golden/lod.cmake) hold no NaN or Inf.
TEST_F(LodGl, GoldenScenesRenderFinite) {
    const char* files[] = {"single_simple_pine.json", "paper_5_2_36_trees.json", "paper_5_2_204_trees.json"};
    for (const char* f : files) {
        scene::Scene s = scene::loadScene(std::string(CONIFER_TEST_SCENES "/") + f);
        for (const char* level : {"1", "2", "3", "auto"}) {
            if (std::string(f) != "single_simple_pine.json" && std::string(level) != "auto") continue;
            render::FrameStats st;
            const image::LinearImage img = renderLevel(s, level, render::sceneCamera(s), 80, 60, 1, &st);
            EXPECT_TRUE(allFinite(img)) << f << " level " << level;
            if (std::string(level) == "auto")
                std::printf("[lod] %s auto 80x60: trees per level %zu/%zu/%zu, fading %zu, culled %zu\n", f,
                            st.treesPerLevel[1], st.treesPerLevel[2], st.treesPerLevel[3], st.treesFading,
                            st.treesCulled);
        }
    }
}
