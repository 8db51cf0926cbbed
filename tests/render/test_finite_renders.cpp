// Every golden scene, at every level it is drawn with, rendered into the float target and
// scanned: every pixel finite, alpha in [0, 1], radiance non-negative. (The goldens are 8-bit
// PNGs, which would hide a NaN as black.)
#include "gl/shader_library.hpp"
#include "platform/gl_context.hpp"
#include "render/frame_renderer.hpp"
#include "scene/scene.hpp"

#include <cmath>
#include <gtest/gtest.h>
#include <string>

using namespace conifer;

namespace {
struct Case {
    const char* scene;
    const char* level;
};

class FiniteRenderGl : public ::testing::TestWithParam<Case> {};

TEST_P(FiniteRenderGl, EveryPixelFiniteAndInRange) {
    auto context = platform::createHeadlessContext();
    const gl::ShaderLibrary shaders{gl::defaultGlslRoot()};
    scene::Scene s = scene::loadScene(std::string(CONIFER_TEST_SCENES) + "/" + GetParam().scene);
    s.lod.level = GetParam().level;
    render::FrameRenderer renderer(shaders, s);
    renderer.setLod(s.lod);
    render::RenderTarget target(160, 90);
    renderer.render(render::sceneCamera(s), target);
    const image::LinearImage img = target.read();
    size_t bad = 0;
    for (size_t i = 0; i < img.rgba.size(); i += 4) {
        const float* p = &img.rgba[i];
        const bool ok = std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]) &&
                        std::isfinite(p[3]) && p[0] >= 0 && p[1] >= 0 && p[2] >= 0 && p[3] >= 0 &&
                        p[3] <= 1.0f + 1e-6f;
        bad += !ok;
    }
    EXPECT_EQ(bad, 0u) << GetParam().scene << " at level " << GetParam().level;
    EXPECT_TRUE(context->takeErrors().empty());
}

INSTANTIATE_TEST_SUITE_P(
    GoldenScenes, FiniteRenderGl,
    ::testing::Values(Case{"terrain_mountains.json", "0"}, Case{"paper_relief_1024.json", "0"},
                      Case{"single_simple_pine.json", "0"}, Case{"single_simple_pine.json", "1"},
                      Case{"single_simple_pine.json", "2"}, Case{"single_simple_pine.json", "3"},
                      Case{"single_complex_pine.json", "0"}, Case{"single_complex_pine.json", "auto"},
                      Case{"small_forest.json", "0"}, Case{"small_forest.json", "auto"},
                      Case{"paper_5_2_36_trees.json", "auto"}, Case{"paper_5_2_204_trees.json", "auto"},
                      Case{"default.json", "auto"}),
    [](const ::testing::TestParamInfo<Case>& info) {
        std::string name = std::string(info.param.scene) + "_" + info.param.level;
        for (char& c : name)
            if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
        return name;
    });
} // namespace
