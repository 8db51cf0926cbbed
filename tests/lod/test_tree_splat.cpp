// Level 4's sub-pixel trees splatted (glsl/lod/tree_splat.glsl, lod.splat_sub_pixel; docs/lod.md
// "The splat of the sub-pixel trees") against the one-pixel proxies they replace, drawn
// back to front (lod.splat_sub_pixel false), on a stand of 900 pines of 0.3-1.2 px that share
// pixels, floating in the sky (the coverage of a pixel is read from a black and a white sky):
//   - coverage per pixel, 1 - e^(-Σ τ), that of the sorted composite of the same one-pixel
//     squares, 1 - Π (1 - α), within the sums' fixed point (2^-20 a term);
//   - the light per covered area of a pixel, the coverage-weighted mean of its trees' instead
//     of the over operator's, within a stated bound;
//   - the GPU and CPU paths the same image; no one-pixel proxy rasterised (the fragments
//     shaded at most the composite's one a pixel more than without trees, the stats' splats);
//   - a splatted tree behind the terrain does not show.
// The figures are printed ("[splat] ...") and copied into docs/lod.md.
#include "core/rng.hpp"
#include "render/camera.hpp"
#include "render/frame_renderer.hpp"
#include "render/render_target.hpp"
#include "scene/scene.hpp"
#include "world/world.hpp"

#include "lod_isolated.hpp"
#include "lod_test_scene.hpp"
#include "support/gl_suite.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <glm/trigonometric.hpp>

using namespace conifer;
using lodtest::luma;

namespace {

class TreeSplatGl : public conifer::testing::GlSuite {};

using Path = render::FrameRenderer::LodPath;

constexpr int kWidth = 64, kHeight = 48;
constexpr float kDistance = 3000.0f;
constexpr float kLift = 500.0f; // above the flat ground: a horizontal view sees only sky

struct Stand {
    scene::Scene scene;
    world::World world;
    render::CameraView camera;
};

// 900 pines at kDistance, 0.3-1.2 px in radius (their bounding sphere: all below the 1.25 px of
// the one-pixel square), tints and turns varied, spread over ~26 x 22 pixels, 3 rows deep: ~1.5
// trees a pixel. `depthOffset`: the stand's height above (below: under) the ground; `lifted`:
// floating in the sky, the view horizontal, else on (or under) the ground seen from 30° up.
// `varied` false: every tree of tint 1, unturned (the same light per covered area, up to V).
Stand stand(bool lifted, float depthOffset = 0, bool varied = true) {
    scene::Scene sc = scene::parseScene(lodPineScene(R"({ "position": [0, 0] })"), "splat.json",
                                        CONIFER_TEST_SCENES "/../grammars");
    Stand s{sc, world::buildWorld(sc), {}};
    const forest::TreeInstance one = s.world.instances.at(0);
    const float radius = static_cast<float>(s.world.prototypes[0].model.sphereRadiusWorld);
    // The pixel angle that makes a tree of scale 1 0.8 px in radius at kDistance.
    const float pixelAngle = radius / (0.8f * kDistance);
    const float pixelWorld = pixelAngle * kDistance;
    Rng rng(7);
    s.world.instances.clear();
    for (int i = 0; i < 300; ++i)
        for (int row = 0; row < 3; ++row) {
            forest::TreeInstance t = one;
            t.scale = 0.4f + 1.1f * static_cast<float>(rng.uniform());
            const float turn = 6.2831853f * static_cast<float>(rng.uniform());
            const glm::vec3 tint(0.7f + 0.6f * static_cast<float>(rng.uniform()),
                                 0.7f + 0.6f * static_cast<float>(rng.uniform()), 0.8f);
            t.rotationY = varied ? turn : 0.0f;
            t.tint = varied ? tint : glm::vec3(1.0f);
            const float x = (static_cast<float>(rng.uniform()) - 0.5f) * 26 * pixelWorld;
            const float y = (static_cast<float>(rng.uniform()) - 0.5f) * 22 * pixelWorld;
            const float z = (static_cast<float>(row) - 1.0f) * 8 * radius;
            t.position = lifted ? glm::vec3(x, kLift + y, z) : glm::vec3(x, depthOffset, y + z);
            s.world.instances.push_back(t);
        }
    const float fov = 2.0f * glm::degrees(std::atan(0.5f * pixelAngle * kHeight));
    const glm::vec3 target = lifted ? glm::vec3(0, kLift, 0) : glm::vec3(0, 0, 0);
    const glm::vec3 dir = lifted ? glm::vec3(0, 0, 1)
                                 : glm::normalize(glm::vec3(0, std::sin(glm::radians(30.0f)),
                                                            std::cos(glm::radians(30.0f))));
    s.camera = {target + kDistance * dir, target, fov, 0.5f * kDistance, 2.0f * kDistance};
    return s;
}

struct Frame {
    image::LinearImage black, white; // over a black and a white sky
    render::FrameStats stats;
};

// The stand at level 4 (splatted or not, on `path`), over a black and a white sky.
// `crowns`: level 4's crowns through a tree layer of that fraction of the resolution
// (FrameRenderer::setCrownResolution).
Frame renderStand(const gl::ShaderLibrary& shaders, const Stand& st, bool splat, Path path,
                  bool trees = true, double crowns = 1.0) {
    scene::Scene s = st.scene;
    render::FrameRenderer r(shaders, s, st.world);
    r.setWaitForLodCounts(true);
    r.setLodPath(path);
    r.setDrawTrees(trees);
    scene::LodSettings lod = s.lod;
    lod.level = "4";
    lod.splatSubPixel = splat;
    r.setLod(lod);
    r.setCrownResolution(crowns);
    render::RenderTarget target(kWidth, kHeight);
    Frame f;
    s.lights.skyZenith = s.lights.skyHorizon = glm::vec3(0);
    r.render(st.camera, target);
    f.black = target.read();
    f.stats = r.stats();
    s.lights.skyZenith = s.lights.skyHorizon = glm::vec3(1);
    r.render(st.camera, target);
    f.white = target.read();
    return f;
}

double maxAbsDifference(const image::LinearImage& a, const image::LinearImage& b) {
    double m = 0;
    for (int y = 0; y < a.height; ++y)
        for (int x = 0; x < a.width; ++x)
            for (int c = 0; c < 3; ++c)
                m = std::max(m, static_cast<double>(std::abs(a.pixel(x, y)[c] - b.pixel(x, y)[c])));
    return m;
}

// Coverage and light per covered area per pixel, splat against the sorted one-pixel squares.
struct SplatErrors {
    double coverSorted = 0, coverSplat = 0, maxCover = 0; // pixels; max |Δ coverage| a pixel
    double light = 0,
           maxLight = 0; // light per covered area: over the stand, max a pixel (relative)
    int treePixels = 0, shared = 0; // pixels covered more than 1e-3, more than half
};
SplatErrors compare(const Frame& sorted, const Frame& splat) {
    SplatErrors e;
    double lightSorted = 0, lightSplat = 0;
    for (int y = 0; y < kHeight; ++y)
        for (int x = 0; x < kWidth; ++x) {
            const double a0 =
                1.0 - (luma(sorted.white.pixel(x, y)) - luma(sorted.black.pixel(x, y)));
            const double a1 = 1.0 - (luma(splat.white.pixel(x, y)) - luma(splat.black.pixel(x, y)));
            e.coverSorted += a0;
            e.coverSplat += a1;
            e.maxCover = std::max(e.maxCover, std::abs(a1 - a0));
            lightSorted += luma(sorted.black.pixel(x, y));
            lightSplat += luma(splat.black.pixel(x, y));
            if (a0 > 1e-3) {
                ++e.treePixels;
                const double c0 = luma(sorted.black.pixel(x, y)) / a0,
                             c1 = luma(splat.black.pixel(x, y)) / a1;
                e.maxLight = std::max(e.maxLight, std::abs(c1 / c0 - 1));
            }
            if (a0 > 0.5)
                ++e.shared;
        }
    e.light = (lightSplat / e.coverSplat) / (lightSorted / e.coverSorted) - 1;
    return e;
}

} // namespace

// Coverage per pixel and light per covered area, splat against the sorted one-pixel squares
// (trees of varied and of equal light); the two paths; the proxies not rasterised.
TEST_F(TreeSplatGl, SplattedTreesCoverWhatTheirSortedSquaresCover) {
    const std::size_t trees = 900;
    for (const bool varied : {true, false}) {
        const char* what = varied ? "tints and turns varied" : "one tint, unturned";
        const Stand st = stand(true, 0, varied);
        ASSERT_EQ(st.world.instances.size(), trees);
        const Frame sorted = renderStand(*shaders_, st, false, Path::Gpu);
        const Frame splat = renderStand(*shaders_, st, true, Path::Gpu);
        ASSERT_EQ(splat.stats.treesPerLevel[4], trees);
        const SplatErrors e = compare(sorted, splat);
        std::printf("[splat] %s: %zu trees, %d tree pixels (%d over half covered): coverage %.4f / "
                    "%.4f px (sorted / "
                    "splat, %+.5f %%), max per pixel %.2e; light per covered area %+.4f %% over "
                    "the stand, max per pixel "
                    "%.3f %%\n",
                    what, trees, e.treePixels, e.shared, e.coverSorted, e.coverSplat,
                    100 * (e.coverSplat / e.coverSorted - 1), e.maxCover, 100 * e.light,
                    100 * e.maxLight);
        ASSERT_GT(e.treePixels, 200) << what;
        ASSERT_GT(e.shared, 20) << what; // pixels that several trees share
        // The same coverage: 1 - e^(-Σ τ) = 1 - Π (1 - α) up to the sums' 2^-20 a term and the
        // float readback (measured 7e-7: the bound is 100 times that).
        EXPECT_LT(e.maxCover, 1e-4) << what;
        EXPECT_LT(std::abs(e.coverSplat / e.coverSorted - 1), 1e-5) << what;
        // The light per covered area: the pixel's trees' mean weighted by coverage instead of by
        // what the nearer ones leave. Trees of one light: the same (up to their V), 0.1 %; tints
        // of ±30 % and turned (the sun from another side of the tables): measured 9.3 % at worst
        // a pixel, -0.10 % over the stand; bounds 15 % and 0.3 %.
        EXPECT_LT(e.maxLight, varied ? 0.15 : 1e-3) << what;
        EXPECT_LT(std::abs(e.light), varied ? 3e-3 : 1e-4) << what;
        if (!varied)
            continue;

        // Both paths splat the same trees into the same sums.
        const Frame splatCpu = renderStand(*shaders_, st, true, Path::Cpu);
        EXPECT_EQ(maxAbsDifference(splat.black, splatCpu.black), 0.0);
        EXPECT_EQ(maxAbsDifference(splat.white, splatCpu.white), 0.0);

        // No proxy rasterised: every tree splatted, and the fragments at most the composite's one
        // a pixel above the frame without trees (a one-pixel proxy costs >= 1, here ~16 on
        // llvmpipe).
        const Frame none = renderStand(*shaders_, st, true, Path::Gpu, false);
        EXPECT_EQ(splat.stats.treeSplats, trees);
        EXPECT_EQ(sorted.stats.treeSplats, 0u);
        if (none.stats.fragmentsShaded >= 0) {
            const long long extraSplat = splat.stats.fragmentsShaded - none.stats.fragmentsShaded;
            const long long extraSorted = sorted.stats.fragmentsShaded - none.stats.fragmentsShaded;
            std::printf("[splat] fragments above the frame without trees: %lld splatted, %lld "
                        "one-pixel proxies\n",
                        extraSplat, extraSorted);
            EXPECT_LE(extraSplat, static_cast<long long>(kWidth) * kHeight);
            EXPECT_GE(extraSorted, static_cast<long long>(trees));
        }
    }
}

// In a reduced crowns' layer (lod.crown_resolution 1/2: the proxies fitted in its texels, the
// splats tested against its own depth and composited under its crowns): the same coverage as
// the sorted one-texel squares, both paths alike, fewer fragments.
TEST_F(TreeSplatGl, InAReducedCrownLayerTheSplatCoversWhatTheSquaresCover) {
    const Stand st = stand(true, 0, false);
    const Frame sorted = renderStand(*shaders_, st, false, Path::Gpu, true, 0.5);
    const Frame splat = renderStand(*shaders_, st, true, Path::Gpu, true, 0.5);
    const Frame splatCpu = renderStand(*shaders_, st, true, Path::Cpu, true, 0.5);
    ASSERT_EQ(splat.stats.crownResolution, 0.5);
    const SplatErrors e = compare(sorted, splat);
    std::printf("[splat] crowns 1/2: %d tree pixels: coverage %.4f / %.4f px (sorted / splat), max "
                "per pixel %.2e; light "
                "per covered area %+.4f %%, max per pixel %.3f %%; fragments %lld / %lld\n",
                e.treePixels, e.coverSorted, e.coverSplat, e.maxCover, 100 * e.light,
                100 * e.maxLight, sorted.stats.fragmentsShaded, splat.stats.fragmentsShaded);
    ASSERT_GT(e.treePixels, 200);
    EXPECT_LT(e.maxCover, 1e-4);
    EXPECT_LT(std::abs(e.coverSplat / e.coverSorted - 1), 1e-5);
    EXPECT_LT(e.maxLight, 1e-3);
    EXPECT_EQ(maxAbsDifference(splat.black, splatCpu.black), 0.0);
    EXPECT_EQ(maxAbsDifference(splat.white, splatCpu.white), 0.0);
    if (splat.stats.fragmentsShaded >= 0) {
        EXPECT_LT(splat.stats.fragmentsShaded, sorted.stats.fragmentsShaded);
    }
}

// A splatted tree in front of a larger level-4 tree (the sub-pixel trees are composited under
// every level-4 draw: the ordering argument fails there). One pine marched at ~10 px in radius
// and 35 pines of 0.8 px (scale 0.04) at half its distance over it, each in a pixel of its own:
// per pixel the coverage is the same, and the light differs from the sorted composite's
// (small over big) by exactly α_s α_b (c_s − c_b) = C_s α_b − α_s C_b (big over small), from
// the two kinds rendered alone; its size is printed (docs/lod.md "The splat of the sub-pixel
// trees").
TEST_F(TreeSplatGl, SplattedTreeInFrontOfALargerOneGoesBehindItByItsCoverageTimesTheirDifference) {
    const scene::Scene sc = scene::parseScene(lodPineScene(R"({ "position": [0, 0] })"),
                                              "splat.json", CONIFER_TEST_SCENES "/../grammars");
    const world::World grown = world::buildWorld(sc);
    const forest::TreeInstance one = grown.instances.at(0);
    const forest::TreeModel& m = grown.prototypes[0].model;
    const float radius = static_cast<float>(m.sphereRadiusWorld);
    const float pixelAngle = radius / (10.0f * kDistance); // the big tree 10 px in radius
    const glm::vec3 centre(0, kLift + static_cast<float>(m.sphereCentre.y), 0);
    std::vector<forest::TreeInstance> big{one}, small;
    big[0].position = glm::vec3(0, kLift, 0);
    const float near = 0.5f * kDistance, scale = 0.04f;
    for (int i = 0; i < 35; ++i) {
        // A grid 2 px across and 3 px up apart over the big tree's crown, at half its distance.
        const float px = 2.0f * static_cast<float>(i % 5 - 2),
                    py = 3.0f * static_cast<float>(i / 5 - 3);
        forest::TreeInstance t = one;
        t.scale = scale;
        t.tint = glm::vec3(1.3f, 1.1f, 0.8f); // lighter than the big one: a difference to see
        const glm::vec3 at =
            centre + glm::vec3(px, py, 0) * (pixelAngle * near) + glm::vec3(0, 0, kDistance - near);
        t.position = at - glm::vec3(0, scale * static_cast<float>(m.sphereCentre.y), 0);
        small.push_back(t);
    }
    const float fov = 2.0f * glm::degrees(std::atan(0.5f * pixelAngle * kHeight));
    const render::CameraView cam{centre + glm::vec3(0, 0, kDistance), centre, fov, 0.1f * kDistance,
                                 2.0f * kDistance};
    auto render = [&](const std::vector<forest::TreeInstance>& trees, bool splat) {
        Stand st{sc, grown, cam};
        st.world.instances = trees;
        return renderStand(*shaders_, st, splat, Path::Gpu);
    };
    std::vector<forest::TreeInstance> both = big;
    both.insert(both.end(), small.begin(), small.end());
    const Frame sorted = render(both, false), splat = render(both, true);
    const Frame bigAlone = render(big, true), smallAlone = render(small, true);
    EXPECT_EQ(splat.stats.treeSplats, small.size());
    double maxCover = 0, maxModel = 0, maxError = 0, maxRelative = 0;
    int pixels = 0;
    for (int y = 0; y < kHeight; ++y)
        for (int x = 0; x < kWidth; ++x) {
            auto alpha = [&](const Frame& f) {
                return 1.0 - (luma(f.white.pixel(x, y)) - luma(f.black.pixel(x, y)));
            };
            const double as = alpha(smallAlone), ab = alpha(bigAlone);
            const double Cs = luma(smallAlone.black.pixel(x, y)),
                         Cb = luma(bigAlone.black.pixel(x, y));
            maxCover = std::max(maxCover, std::abs(alpha(splat) - alpha(sorted)));
            const double measured = luma(sorted.black.pixel(x, y)) - luma(splat.black.pixel(x, y));
            const double model = Cs * ab - as * Cb; // α_s α_b (c_s − c_b)
            maxModel = std::max(maxModel, std::abs(model));
            maxError = std::max(maxError, std::abs(measured - model));
            if (as > 1e-3 && ab > 1e-3) {
                ++pixels;
                maxRelative =
                    std::max(maxRelative, std::abs(model) / luma(sorted.black.pixel(x, y)));
            }
        }
    std::printf("[splat] %zu trees of 0.8 px in front of one of 10 px (%d pixels shared): coverage "
                "per pixel within "
                "%.2e; the light off by at most %.2e (%.2f %% of the pixel's), the model a_s a_b "
                "(c_s - c_b) "
                "within %.2e of it\n",
                small.size(), pixels, maxCover, maxModel, 100 * maxRelative, maxError);
    ASSERT_GE(pixels, 10); // measured 13: the crown is narrower than its sphere
    EXPECT_LT(maxCover, 1e-4);
    EXPECT_GT(maxModel, 1e-4); // the order's error is there to measure
    EXPECT_LT(maxError, 1e-4);
}

// A stand under the ground (its crowns 60 m below it), seen from above at 30°: the terrain
// hides every tree, splatted or drawn, so the image is the one without trees, exactly; the same
// stand on the ground shows (the test can fail).
TEST_F(TreeSplatGl, SplattedTreesBehindTheTerrainDoNotShow) {
    const Stand under = stand(false, -60.0f), on = stand(false, 0.0f);
    for (const Path path : {Path::Gpu, Path::Cpu}) {
        const char* what = path == Path::Gpu ? "GPU path" : "CPU path";
        const Frame none = renderStand(*shaders_, under, true, path, false);
        const Frame hidden = renderStand(*shaders_, under, true, path);
        const Frame shown = renderStand(*shaders_, on, true, path);
        EXPECT_EQ(hidden.stats.treesPerLevel[4], under.world.instances.size()) << what;
        EXPECT_EQ(maxAbsDifference(hidden.black, none.black), 0.0) << what;
        EXPECT_GT(maxAbsDifference(shown.black, none.black), 0.01) << what;
        if (path == Path::Gpu) {
            EXPECT_EQ(hidden.stats.treeSplats, under.world.instances.size());
        }
    }
}

// The shipped scenes, splat against the sorted one-pixel proxies (the same renderer, GPU path):
// the tree signal (the light the trees take from their own background, summed over the frame:
// coverage and light per covered area together) and the tree pixels' largest change. By default
// the 10^3-tree scale scene at 160x90; CONIFER_SPLAT_SCENES="file@WxH,..." (under
// assets/scenes) measures others (docs/lod.md's figures), lines "[splat-scene]".
TEST_F(TreeSplatGl, ShippedScenesKeepTheirTreeSignal) {
    std::string list = "bench_scale_1000_trees.json@160x90";
    const char* given = std::getenv("CONIFER_SPLAT_SCENES");
    if (given && *given)
        list = given;
    std::size_t start = 0;
    while (start < list.size()) {
        const std::size_t comma = std::min(list.find(',', start), list.size());
        const std::string item = list.substr(start, comma - start);
        start = comma + 1;
        const std::size_t at = item.find('@'), x = item.find('x', at);
        ASSERT_NE(at, std::string::npos) << item;
        const std::string file = item.substr(0, at);
        const int w = std::stoi(item.substr(at + 1, x - at - 1)), h = std::stoi(item.substr(x + 1));
        const scene::Scene s = scene::loadScene(std::string(CONIFER_TEST_SCENES "/") + file);
        render::FrameRenderer r(*shaders_, s);
        r.setWaitForLodCounts(true);
        render::RenderTarget target(w, h);
        const render::CameraView cam = render::sceneCamera(s);
        auto frame = [&](bool trees, bool splat) {
            r.setDrawTrees(trees);
            scene::LodSettings lod = s.lod;
            lod.splatSubPixel = splat;
            r.setLod(lod);
            r.render(cam, target);
            return target.read();
        };
        const image::LinearImage bg = frame(false, true), sorted = frame(true, false),
                                 splat = frame(true, true);
        const render::FrameStats st = r.stats();
        double signalSorted = 0, signalSplat = 0, maxDiff = 0, sq = 0;
        std::size_t pixels = 0;
        for (int y = 0; y < h; ++y)
            for (int x0 = 0; x0 < w; ++x0) {
                const float *b = bg.pixel(x0, y), *a0 = sorted.pixel(x0, y),
                            *a1 = splat.pixel(x0, y);
                signalSorted += luma(a0) - luma(b);
                signalSplat += luma(a1) - luma(b);
                bool tree = false;
                for (int c = 0; c < 3; ++c)
                    tree = tree || std::abs(a0[c] - b[c]) > 1e-3f;
                if (!tree)
                    continue;
                ++pixels;
                for (int c = 0; c < 3; ++c) {
                    const double d = a1[c] - a0[c];
                    maxDiff = std::max(maxDiff, std::abs(d));
                    sq += d * d;
                }
            }
        const double signal = signalSplat / signalSorted - 1;
        std::printf("[splat-scene] %s %dx%d: %zu level-4 trees, %zu splatted; %zu tree pixels; "
                    "tree signal %+.4f %% "
                    "of the sorted proxies'; tree pixels RMSE %.2e, max %.2e\n",
                    file.c_str(), w, h, st.treesPerLevel[4], st.treeSplats, pixels, 100 * signal,
                    pixels ? std::sqrt(sq / (3.0 * pixels)) : 0.0, maxDiff);
        if (!given) {
            EXPECT_GT(st.treeSplats, 0u)
                << file; // (the default forest and the 10^4 view at 1280x720 have none)
        }
        ASSERT_GT(pixels, 0u) << file;
        // Coverage is the same; the light per covered area a coverage-weighted mean of trees of
        // one species: the frame's tree signal within 0.5 %.
        EXPECT_LT(std::abs(signal), 5e-3) << file;
    }
}
