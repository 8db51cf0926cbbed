// Scene files: defaults, every shipped scene parses, and each kind of bad value names the
// file, the key path and the reason. CPU only.
#include "core/error.hpp"
#include "scene/scene.hpp"

#include <filesystem>
#include <glm/geometric.hpp>
#include <gtest/gtest.h>

using namespace conifer;

namespace {
std::string errorOf(const std::string& json) {
    try {
        scene::parseScene(json, "s.json", scene::defaultAssetsRoot() / "scenes");
    } catch (const InputError& e) {
        return e.what();
    }
    return "";
}
} // namespace

TEST(SceneCpu, EmptyObjectGivesDefaults) {
    const scene::Scene s = scene::parseScene("{}", "s.json", ".");
    EXPECT_EQ(s.image.width, 960);
    EXPECT_EQ(s.terrain.subdivisions, 9);
    EXPECT_EQ(s.lights.suns.size(), 1u);
    EXPECT_EQ(s.lod.level, "auto");
    EXPECT_FALSE(s.lod.twigSelfShadowing);
    EXPECT_TRUE(scene::parseScene(R"({"lod": {"twig_self_shadowing": true}})", "s.json", ".").lod.twigSelfShadowing);
    EXPECT_EQ(s.lod.crownOcclusion, "off");
    EXPECT_EQ(scene::parseScene(R"({"lod": {"crown_occlusion": "cull"}})", "s.json", ".").lod.crownOcclusion, "cull");
    EXPECT_TRUE(s.lod.footprintMarch);
    EXPECT_FALSE(scene::parseScene(R"({"lod": {"footprint_march": false}})", "s.json", ".").lod.footprintMarch);
    EXPECT_TRUE(s.lod.splatSubPixel);
    EXPECT_FALSE(scene::parseScene(R"({"lod": {"splat_sub_pixel": false}})", "s.json", ".").lod.splatSubPixel);
    EXPECT_THROW(scene::parseScene(R"({"lod": {"splat_sub_pixel": 3}})", "s.json", "."), InputError);
    EXPECT_EQ(s.contentHash, scene::fnv1aHex("{}"));
}

TEST(SceneCpu, EveryShippedSceneParses) {
    int scenes = 0;
    for (const auto& e : std::filesystem::directory_iterator(scene::defaultAssetsRoot() / "scenes")) {
        if (e.path().extension() != ".json") continue;
        EXPECT_NO_THROW(scene::loadScene(e.path())) << e.path();
        ++scenes;
    }
    EXPECT_GE(scenes, 2);
}

TEST(SceneCpu, ErrorsNameFileKeyPathAndReason) {
    EXPECT_EQ(errorOf(R"({"camera": {"fov": 400}})"), "s.json: camera.fov: must be in [1, 170], got 400");
    EXPECT_EQ(errorOf(R"({"camera": {"fov": "x"}})"), "s.json: camera.fov: expected a number, got string");
    EXPECT_EQ(errorOf(R"({"terrain": {"mountain": 2}})"), "s.json: terrain.mountain: unknown key");
    EXPECT_EQ(errorOf(R"({"lights": {"suns": [{}, {"color": [1, 2]}]}})"),
              "s.json: lights.suns[1].color: expected an array of 3 numbers");
    EXPECT_EQ(errorOf(R"({"image": {"width": 2.5}})"), "s.json: image.width: expected an integer, got a fraction");
    EXPECT_NE(errorOf("{\"seed\": 1,}").find("s.json: invalid JSON: parse error at line 1"), std::string::npos);
    EXPECT_NE(errorOf(R"({"camera": {"fov": 1e999}})").find("number overflow"), std::string::npos);
    EXPECT_EQ(errorOf(R"({"prototypes": [{"name": "a", "grammar": "nope.lsys"}]})").rfind("s.json: prototypes[0].grammar: file 'nope.lsys' not found", 0), 0u);
    EXPECT_EQ(errorOf(R"({"prototypes": [{"name": "a"}, {"name": "a"}]})"), "s.json: prototypes[1].name: duplicate prototype name 'a'");
    EXPECT_EQ(errorOf(R"({"lod": {"twig_self_shadowing": 1}})").rfind("s.json: lod.twig_self_shadowing: expected", 0), 0u);
    EXPECT_EQ(errorOf(R"({"lod": {"footprint_march": "yes"}})").rfind("s.json: lod.footprint_march: expected", 0), 0u);
    EXPECT_EQ(errorOf(R"({"lod": {"crown_occlusion": "some"}})"),
              "s.json: lod.crown_occlusion: expected \"cull\", \"layer\" or \"off\", got \"some\"");
    EXPECT_EQ(errorOf(R"({"forest": {"count": 3}})"), "s.json: forest.count: the forest has trees but the scene defines no prototypes");
}

TEST(SceneCpu, GrammarResolvesNextToSceneThenAssets) {
    const scene::Scene s = scene::parseScene(R"({"prototypes": [{"name": "p", "grammar": "simple_pine.lsys",
        "defines": {"BRANCHES": 12}, "needles": {"per_cone": 20, "angle": 30}}]})", "s.json", "/nonexistent");
    ASSERT_EQ(s.prototypes.size(), 1u);
    EXPECT_TRUE(std::filesystem::exists(s.prototypes[0].grammar));
    EXPECT_EQ(s.prototypes[0].defines.at("BRANCHES"), 12.0);
    EXPECT_EQ(s.prototypes[0].needlesPerCone, 20);
    EXPECT_DOUBLE_EQ(s.prototypes[0].needleAngleDegrees, 30.0);
}

TEST(SceneCpu, ShadowsAndAtmosphereAreOffWhenAbsentAndValidated) {
    const scene::Scene off = scene::parseScene("{}", "s.json", ".");
    EXPECT_FALSE(off.lights.suns[0].shadows.enabled);
    EXPECT_FALSE(off.atmosphere.enabled);
    const scene::Scene on = scene::parseScene(
        R"({"lights": {"suns": [{"shadows": {"resolution": 512}}, {}]},
            "atmosphere": {"density": 0.002, "height_falloff": 0.02, "color": [0.5, 0.6, 0.7]}})", "s.json", ".");
    EXPECT_TRUE(on.lights.suns[0].shadows.enabled);
    EXPECT_EQ(on.lights.suns[0].shadows.resolution, 512);
    EXPECT_FALSE(on.lights.suns[1].shadows.enabled);
    EXPECT_TRUE(on.atmosphere.enabled);
    EXPECT_DOUBLE_EQ(on.atmosphere.densityPerWorld, 0.002);
    EXPECT_DOUBLE_EQ(on.atmosphere.heightFalloffPerWorld, 0.02);
    EXPECT_FLOAT_EQ(on.atmosphere.color.y, 0.6f);
    // The fog colour defaults to the sky's horizon.
    EXPECT_EQ(scene::parseScene(R"({"atmosphere": {}})", "s.json", ".").atmosphere.color, off.lights.skyHorizon);
    EXPECT_EQ(errorOf(R"({"lights": {"suns": [{"shadows": {"resolution": 32}}]}})"),
              "s.json: lights.suns[0].shadows.resolution: must be in [64, 8192], got 32");
    EXPECT_EQ(errorOf(R"({"lights": {"suns": [{"shadows": true}]}})"),
              "s.json: lights.suns[0].shadows: expected an object, got boolean");
    EXPECT_EQ(errorOf(R"({"lights": {"suns": [{"shadows": {"size": 1}}]}})"), "s.json: lights.suns[0].shadows.size: unknown key");
    EXPECT_EQ(errorOf(R"({"atmosphere": {"density": -1}})"), "s.json: atmosphere.density: must be in [0, 1], got -1");
    EXPECT_EQ(errorOf(R"({"atmosphere": {"fog": 1}})"), "s.json: atmosphere.fog: unknown key");
    EXPECT_EQ(errorOf(R"({"atmosphere": 3})"), "s.json: atmosphere: expected an object, got number");
}

TEST(SceneCpu, SavedLightsAndAtmosphereRoundTripAndKeepOtherKeys) {
    const std::string original = R"({"seed": 7, "camera": {"fov": 30}, "lights": {"suns": [{"intensity": 1}]}})";
    scene::Scene s = scene::parseScene(original, "s.json", ".");
    s.lights.suns[0].dirToLight = glm::normalize(glm::vec3(0.2f, 0.5f, -0.3f));
    s.lights.suns[0].shadows = {true, 1024};
    s.atmosphere.enabled = true;
    s.atmosphere.densityPerWorld = 0.003;
    const std::string saved = scene::sceneJsonWithLights(original, "s.json", s);
    const scene::Scene back = scene::parseScene(saved, "s.json", ".");
    EXPECT_EQ(back.seed, 7u);
    EXPECT_DOUBLE_EQ(back.camera.fovDegrees, 30.0);
    EXPECT_NEAR(glm::length(back.lights.suns[0].dirToLight - s.lights.suns[0].dirToLight), 0.0f, 1e-6f);
    EXPECT_TRUE(back.lights.suns[0].shadows.enabled);
    EXPECT_EQ(back.lights.suns[0].shadows.resolution, 1024);
    EXPECT_TRUE(back.atmosphere.enabled);
    EXPECT_DOUBLE_EQ(back.atmosphere.densityPerWorld, 0.003);
    s.atmosphere.enabled = false;
    s.lights.suns[0].shadows.enabled = false;
    const scene::Scene off = scene::parseScene(scene::sceneJsonWithLights(saved, "s.json", s), "s.json", ".");
    EXPECT_FALSE(off.atmosphere.enabled);
    EXPECT_FALSE(off.lights.suns[0].shadows.enabled);
}
