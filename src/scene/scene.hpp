#pragma once
// The scene file: JSON, validated strictly (unknown keys, wrong types, out-of-range or
// non-finite values are rejected with the file, the key path and the reason).
// The format is documented in README.md, "Scene files".
#include "terrain/fractal_terrain.hpp"

#include <cstdint>
#include <filesystem>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace conifer::scene {

struct Camera {
    glm::vec3 eye{0, 60, 260};
    glm::vec3 target{0, 20, 0};
    double fovDegrees = 45.0; // vertical
    double nearWorld = 0.1;
    double farWorld = 5000.0;
};

struct ImageSettings {
    int width = 960;
    int height = 540;
    int samplesPerPixel = 1;
};

// `lights.suns[].shadows` (README, Shadows): a transmittance map of this sun, filled by the
// levels' own opacity (render/shadow_pass.hpp). Absent: the sun casts no shadow.
struct SunShadows {
    bool enabled = false;
    int resolution = 2048; // texels per side of the sun's map
};

struct SunLight {
    glm::vec3 dirToLight{0.4f, 0.8f, 0.3f}; // unit, world space, towards the light
    glm::vec3 color{1.0f, 0.96f, 0.9f};
    float intensity = 2.6f;
    SunShadows shadows;
};

struct Lights {
    std::vector<SunLight> suns{SunLight{}};
    glm::vec3 skyColor{0.55f, 0.68f, 0.9f}; // ambient sky radiance (uniform hemisphere)
    float skyIntensity = 0.45f;
    glm::vec3 skyZenith{0.30f, 0.48f, 0.80f}; // background gradient, linear
    glm::vec3 skyHorizon{0.75f, 0.83f, 0.92f};
    // `lights.sky.occlusion` (docs/shadows.md, Sky occlusion): the sky's ambient term occluded
    // by the crown around each point, from a per-prototype grid of sky visibility through the
    // level-4 medium (render/sky_occlusion.hpp). Off: the shaders are built without it.
    bool skyOcclusion = false;
};

// `atmosphere` (README, Aerial perspective): an exponential-height fog, extinction
// density * exp(-height_falloff * y) per metre at altitude y, in-scattering `color`.
// Absent: no aerial perspective, and the shaders are built without it.
struct Atmosphere {
    bool enabled = false;
    double densityPerWorld = 0.0015;    // extinction at y = 0 (1/m)
    double heightFalloffPerWorld = 0.01; // 1/m; 0: uniform
    glm::vec3 color{0.75f, 0.83f, 0.92f};
};

struct Material {
    glm::vec3 diffuse{0.18f, 0.30f, 0.10f};
    glm::vec3 specular{0.08f, 0.08f, 0.08f};
    float shininess = 20.0f;
};

struct TreePrototype {
    std::string name = "pine";
    std::filesystem::path grammar;          // resolved path of the .lsys file
    int steps = -1;                         // -1: the grammar's own
    std::map<std::string, double> defines;  // overrides of the grammar's #define constants
    std::int64_t seed = -1;                 // the derivation's seed (stochastic rules); -1: the scene's
    int needlesPerCone = 16;
    double needleLengthWorld = 0.12;
    double needleRadiusWorld = 0.0012;
    double needleAngleDegrees = 45.0;
    double coneSpacingWorld = 0.0;          // 0: dh = 2 pi R / N (seed §4.2)
    double heightWorld = 0.0;               // 0: as the grammar grows it
    Material needle{};
    Material bark{{0.22f, 0.15f, 0.10f}, {0.02f, 0.02f, 0.02f}, 8.0f};
    // The bark's colour by height ("bark_upper": a Scots pine's orange upper stem and crown
    // branches over its grey-brown lower bole): bark.diffuse below `from` of the tree's height,
    // upperDiffuse above `to`, linear between. Absent: one colour, bark.diffuse.
    struct BarkUpper {
        glm::vec3 diffuse{0.22f, 0.15f, 0.10f};
        double from = 0.5, to = 0.5; // fractions of the tree's height (its highest wood point)
    };
    std::optional<BarkUpper> barkUpper;
};

struct ExplicitTree {
    std::string prototype;
    glm::vec2 positionXZ{0, 0};
    float rotationDegrees = 0;
    float scale = 1;
};

struct ForestSettings {
    int count = 0;
    double minSpacingWorld = 6.0;
    glm::vec2 altitudeRange{-1e9f, 1e9f};
    double maxSlopeDegrees = 35.0;
    glm::vec2 scaleRange{0.8f, 1.2f};
    std::vector<std::string> prototypes; // empty: all
    std::vector<ExplicitTree> trees;
};

struct LodSettings {
    std::string level = "auto"; // "auto" or "0".."4"
    double lim1World = 0;       // 0: derived from the primitives' projected size
    double lim2World = 0;
    double lim3World = 0;       // level 4, the whole tree (0: where its volume cell is a pixel)
    double fadeBand = 0.15;     // fraction of the limit over which two levels blend
    // Level 3: the twig medium shadows its needles along the light (seed §4.2.3). Off by
    // default: the needles of levels 0-2 are lit without shadowing, and each level must
    // reproduce the one below (with it level 3 is 14-30 % darker, docs/lod-accuracy.md).
    bool twigSelfShadowing = false;
    // Level 4's crowns (render/lod_pass.hpp, docs/lod.md "The tree layer"): "off" back to front
    // straight over the frame; "layer" front to back into a tree layer laid over the frame (the
    // same image up to float rounding); "cull" the layer, and no march where the crowns in front
    // left the pixel opaque. Off by default: on the shipped scenes the crowns are translucent
    // (the default forest culls 3.9 % of its marches) and the layer's composite costs a
    // fragment a pixel.
    std::string crownOcclusion = "off";
    // Level 4's crowns drawn at this fraction of the frame's resolution per axis, in
    // [kMinCrownResolution, 1] (docs/lod.md "The tree layer at reduced resolution"): below 1
    // through a tree layer of that size ("layer" where crownOcclusion is "off"), upsampled
    // along the frame's depth edges. 1, full resolution, by default.
    double crownResolution = 1.0;
    // Level 4's march matched to the pixel footprint (docs/lod.md "The march matched to the
    // pixel footprint"), in a crowns' layer of 1/4 or less (crownResolution <= 0.25): where a layer texel
    // spans 2^(l+1) grid cells at the crown, the density pre-filtered over 2^l cells (mip l)
    // with steps of 2^l cells; false marches every ray a cell a step.
    bool footprintMarch = true;
    // Level 4's trees of one pixel splatted into their pixel (order-independent sums) instead
    // of rasterised (docs/lod.md "The splat of the sub-pixel trees"); false: their one-pixel proxies drawn.
    bool splatSubPixel = true;
};
constexpr double kMinCrownResolution = 0.0625; // 1/16

struct Scene {
    std::string file;        // path given, or "<default>"
    std::string contentHash; // FNV-1a 64 of the file bytes, hex
    std::uint64_t seed = 1;
    Camera camera;
    ImageSettings image;
    terrain::TerrainParams terrain;
    Lights lights;
    Atmosphere atmosphere;
    std::vector<TreePrototype> prototypes;
    ForestSettings forest;
    LodSettings lod;
};

// Directory of the built-in assets (scenes/, grammars/): $CONIFER_ASSETS_DIR, installed
// share/conifer/assets, or the source tree.
std::filesystem::path defaultAssetsRoot();

Scene parseScene(const std::string& jsonText, const std::string& fileName,
                 const std::filesystem::path& baseDir);
Scene loadScene(const std::filesystem::path& file);
// The default scene, assets/scenes/default.json.
Scene loadDefaultScene();

std::string fnv1aHex(const std::string& bytes);

// The scene file's JSON with what the viewer can change written back into it: the suns
// (direction, colour, intensity, shadows), the sky and the atmosphere (removed when off).
// Every other key of `originalJson` is kept as it was. Throws InputError on bad JSON.
std::string sceneJsonWithLights(const std::string& originalJson, const std::string& fileName, const Scene& scene);

} // namespace conifer::scene
