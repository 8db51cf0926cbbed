// Level 4's march matched to the pixel footprint (lib/tree.glsl treeVolumeMarchFootprint,
// lod.footprint_march; docs/lod.md "The march matched to the pixel footprint"): where a pixel
// spans 2^l grid cells at the crown, the density's mip l with steps of 2^l cells, against the
// full march (every ray a cell a step through the full density) on the same frame.
#include "render/camera.hpp"
#include "render/frame_renderer.hpp"
#include "render/lod_tree.hpp"
#include "render/render_target.hpp"
#include "scene/scene.hpp"

#include "lod_crown_frames.hpp"
#include "tree_signal.hpp"
#include "support/gl_suite.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

using namespace conifer;
using conifer::lodtest::treeSignal;

namespace {

class FootprintMarchGl : public conifer::testing::GlSuite {};

using Path = render::FrameRenderer::LodPath;

// The same per channel: the trees' light against their background's, channel by channel
// (their colour, where the signal above is their brightness).
glm::dvec3 treeSignalRgb(const image::LinearImage& im, const image::LinearImage& treeless) {
    glm::dvec3 sum(0.0);
    for (std::size_t i = 0; i < im.rgba.size() / 4; ++i)
        for (int c = 0; c < 3; ++c)
            sum[c] += im.rgba[4 * i + c] - treeless.rgba[4 * i + c];
    return sum;
}

image::LinearImage renderMarch(render::FrameRenderer& r, const scene::Scene& s,
                               const render::CameraView& cam, render::RenderTarget& target,
                               double resolution, bool footprint) {
    scene::LodSettings lod = s.lod;
    lod.level = "4";
    lod.crownOcclusion = "off";
    lod.crownResolution = resolution;
    lod.footprintMarch = footprint;
    r.setLod(lod);
    r.render(cam, target);
    return target.read();
}

} // namespace

// A mip step keeps a block's transmittance along the axes: a uniform block is itself, a thin
// one keeps its mean (the mass), a clumped one (one dense cell of eight) gets the density whose
// two-cell path has the mean transmittance of its four columns, its channels in proportion.
TEST(FootprintMarchCpu, DensityHalvedKeepsTheBlocksTransmittance) {
    const glm::ivec3 size(2, 2, 2);
    const double cell = 0.25;
    auto halved = [&](const std::vector<glm::vec2>& d) {
        return render::treeDensityHalved(d, size, cell).at(0);
    };
    const glm::vec2 uniform = halved(std::vector<glm::vec2>(8, glm::vec2(3.0f, 1.0f)));
    EXPECT_NEAR(uniform.x, 3.0, 1e-5);
    EXPECT_NEAR(uniform.y, 1.0, 1e-5);
    std::vector<glm::vec2> thin(8, glm::vec2(0.0f));
    for (int k = 0; k < 8; ++k)
        thin[static_cast<std::size_t>(k)] = glm::vec2(1e-4f * float(k), 2e-5f);
    const glm::vec2 t = halved(thin);
    EXPECT_NEAR(t.x, 1e-4 * 3.5, 1e-8);
    EXPECT_NEAR(t.y, 2e-5, 1e-9);
    std::vector<glm::vec2> clump(8, glm::vec2(0.0f));
    clump[5] = glm::vec2(6.0f, 2.0f); // (1, 0, 1)
    const glm::vec2 c = halved(clump);
    const double want = -std::log((3.0 + std::exp(-8.0 * cell)) / 4.0) / (2.0 * cell);
    EXPECT_NEAR(c.x + c.y, want, 1e-5);
    EXPECT_NEAR(c.x / (c.x + c.y), 0.75, 1e-5);
    EXPECT_LT(c.x + c.y, 8.0 / 8.0); // below the mean, 1 a cell
    // Larger volumes: each 2x2x2 block on its own.
    const glm::ivec3 big(4, 2, 2);
    std::vector<glm::vec2> two(16, glm::vec2(0.0f));
    for (int k = 0; k < 16; ++k)
        if ((k & 3) >= 2)
            two[static_cast<std::size_t>(k)] = glm::vec2(3.0f, 1.0f); // x = 2, 3: uniform
    const std::vector<glm::vec2> h = render::treeDensityHalved(two, big, cell);
    ASSERT_EQ(h.size(), 2u);
    EXPECT_EQ(h[0], glm::vec2(0.0f));
    EXPECT_NEAR(h[1].x, 3.0, 1e-5);
}

// Where every marched texel spans less than four cells at its crown (level 0), and in a layer
// above 1/4 of the frame's resolution whatever the footprint, the footprint march is the full
// march, bit for bit (level 0 is treeVolumeMarchSpan itself): the lone pine at 1/4 (it fills
// the frame), §5.2's lone trees at 1 and 1/2 (a few pixels each: at 1/4 they use the mips).
TEST_F(FootprintMarchGl, UnchangedBelowFourCellsATexelAndAtFullResolution) {
    struct Case {
        std::string file;
        double resolution;
    };
    for (const Case& c :
         {Case{"single_simple_pine.json", 0.25}, Case{"paper_5_2_204_trees.json", 1.0},
          Case{"paper_5_2_204_trees.json", 0.5}}) {
        const scene::Scene s = scene::loadScene(std::string(CONIFER_TEST_SCENES "/") + c.file);
        render::FrameRenderer r(*shaders_, s);
        r.setWaitForLodCounts(true);
        r.setCountMarches(true);
        const render::CameraView cam = render::sceneCamera(s);
        render::RenderTarget target(320, 180);
        for (const Path path : {Path::Cpu, Path::Gpu}) {
            r.setLodPath(path);
            const image::LinearImage full = renderMarch(r, s, cam, target, c.resolution, false);
            const image::LinearImage footprint = renderMarch(r, s, cam, target, c.resolution, true);
            ASSERT_GT(r.stats().treeMarches, 300) << c.file << ": the crowns are marched";
            EXPECT_EQ(maxAbsDifference(full, footprint), 0.0)
                << c.file << (path == Path::Cpu ? " CPU" : " GPU");
        }
    }
}

// Where the pixels span several cells, the footprint march against the full march on the same
// frame: the trees' signal (their light against the background's, summed over the frame) and
// their colour (the same per channel). Lone trees of a few texels (§5.2's 204 trees) in the
// crowns' layer at 1/4 and 1/8; the stand of 100 at 1/4 and 1/8; the lone pine, large in the
// frame, in a layer of 1/8 (each texel 8 pixels, under four cells: unchanged).
TEST_F(FootprintMarchGl, TreeSignalAndColourWithinTheirBoundWhereThePixelSpansCells) {
    struct Case {
        std::string file;
        double resolution, signalBound, colourBound;
        bool moves; // some texel spans four cells or more: the mips are used
    };
    const std::vector<Case> cases = {
        {"paper_5_2_204_trees.json", 0.25, 0.02, 0.01, true},
        {"paper_5_2_204_trees.json", 0.125, 0.02, 0.01, false}, // all below 4 texels: integrated
        {"forest_stand_100.json", 0.25, 0.02, 0.01, false},
        {"forest_stand_100.json", 0.125, 0.02, 0.01, true},
        {"single_simple_pine.json", 0.125, 0.02, 0.01, false}};
    for (const Case& c : cases) {
        const scene::Scene s = scene::loadScene(std::string(CONIFER_TEST_SCENES "/") + c.file);
        const scene::Scene bare = withoutTrees(s);
        render::FrameRenderer r(*shaders_, s), rb(*shaders_, bare);
        r.setWaitForLodCounts(true);
        const render::CameraView cam = render::sceneCamera(s);
        render::RenderTarget target(320, 180);
        const image::LinearImage treeless = renderCrowns(rb, bare, "4", "off", cam, target, 1.0);
        for (const Path path : {Path::Cpu, Path::Gpu}) {
            r.setLodPath(path);
            const image::LinearImage full = renderMarch(r, s, cam, target, c.resolution, false);
            const image::LinearImage footprint = renderMarch(r, s, cam, target, c.resolution, true);
            const double signalFull = treeSignal(full, treeless),
                         signal = treeSignal(footprint, treeless);
            ASSERT_LT(signalFull, 0.0) << c.file << ": the crowns darken the frame";
            const double rel = signal / signalFull - 1.0;
            const glm::dvec3 rgbFull = treeSignalRgb(full, treeless),
                             rgb = treeSignalRgb(footprint, treeless);
            // The colour: each channel's share of the signal, against the full march's.
            double colour = 0;
            for (int k = 0; k < 3; ++k)
                colour = std::max(colour,
                                  std::abs((rgb[k] / (rgb.x + rgb.y + rgb.z)) /
                                               (rgbFull[k] / (rgbFull.x + rgbFull.y + rgbFull.z)) -
                                           1.0));
            const double moved = maxAbsDifference(full, footprint);
            std::printf("[footprint-march] %s at %.3g %s: tree signal %+.2f %% (bound %.0f %%), "
                        "colour %.2f %% (bound "
                        "%.0f %%), max pixel difference %.3f\n",
                        c.file.c_str(), c.resolution, path == Path::Cpu ? "CPU" : "GPU",
                        100.0 * rel, 100.0 * c.signalBound, 100.0 * colour, 100.0 * c.colourBound,
                        moved);
            if (c.moves) {
                EXPECT_GT(moved, 0.0) << c.file << " at " << c.resolution << ": the mips are used";
            }
            EXPECT_LE(std::abs(rel), c.signalBound) << c.file << " at " << c.resolution;
            EXPECT_LE(colour, c.colourBound) << c.file << " at " << c.resolution;
        }
    }
}
