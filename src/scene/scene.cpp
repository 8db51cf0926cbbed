#include "scene/scene.hpp"

#include "core/data_dir.hpp"
#include "core/error.hpp"
#include "scene/json_reader.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <glm/geometric.hpp>
#include <sstream>

namespace conifer::scene {

namespace fs = std::filesystem;

fs::path defaultAssetsRoot() {
    return findDataDir("CONIFER_ASSETS_DIR", "assets", "scenes", CONIFER_ASSETS_SOURCE_DIR);
}

std::string fnv1aHex(const std::string& bytes) {
    std::uint64_t h = 0xCBF29CE484222325ull;
    for (unsigned char c : bytes) {
        h ^= c;
        h *= 0x100000001B3ull;
    }
    char buf[17];
    std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
    return buf;
}

namespace {

constexpr double kBig = 1e7; // metres: bounds on any coordinate

Camera readCamera(const JsonReader& r) {
    Camera c;
    c.eye = r.vec3("eye", c.eye, -kBig, kBig);
    c.target = r.vec3("target", c.target, -kBig, kBig);
    c.fovDegrees = r.number("fov", c.fovDegrees, 1.0, 170.0);
    c.nearWorld = r.number("near", c.nearWorld, 1e-4, 1e4);
    c.farWorld = r.number("far", c.farWorld, 1e-2, 1e8);
    if (c.farWorld <= c.nearWorld) r.fail("far", "must be greater than near");
    if (glm::length(c.target - c.eye) <= 0) r.fail("target", "must differ from eye");
    r.done();
    return c;
}

Material readMaterial(const JsonReader& r, Material m) {
    m.diffuse = r.vec3("diffuse", m.diffuse, 0.0, 1.0);
    m.specular = r.vec3("specular", m.specular, 0.0, 1.0);
    m.shininess = static_cast<float>(r.number("shininess", m.shininess, 1.0, 1e4));
    r.done();
    return m;
}

fs::path resolveAsset(const JsonReader& r, const std::string& key, const std::string& name,
                      const fs::path& baseDir) {
    if (name.empty()) r.fail(key, "must name a file");
    std::error_code ec;
    for (const fs::path& candidate : {baseDir / name, defaultAssetsRoot() / name,
                                      defaultAssetsRoot() / "grammars" / name}) {
        if (fs::is_regular_file(candidate, ec)) return candidate;
    }
    r.fail(key, "file '" + name + "' not found (looked next to the scene and in " +
                    defaultAssetsRoot().string() + ")");
}

TreePrototype readPrototype(const JsonReader& r, const fs::path& baseDir) {
    TreePrototype p;
    p.name = r.string("name", p.name);
    p.grammar = resolveAsset(r, "grammar", r.string("grammar", "simple_pine.lsys"), baseDir);
    p.steps = r.integer("steps", p.steps, -1, 64);
    // Two prototypes of one grammar with different seeds are two different trees of a species.
    p.seed = r.integer("seed", -1, -1, 2147483647);
    const JsonReader defines = r.object("defines");
    for (auto it = defines.value().begin(); it != defines.value().end(); ++it) {
        p.defines[it.key()] = defines.number(it.key(), 0, -1e9, 1e9);
    }
    defines.done();
    const JsonReader needles = r.object("needles");
    p.needlesPerCone = needles.integer("per_cone", p.needlesPerCone, 1, 1000);
    p.needleLengthWorld = needles.number("length", p.needleLengthWorld, 1e-5, 10.0);
    p.needleRadiusWorld = needles.number("radius", p.needleRadiusWorld, 1e-7, 1.0);
    p.needleAngleDegrees = needles.number("angle", p.needleAngleDegrees, 0.01, 89.99);
    p.coneSpacingWorld = needles.number("cone_spacing", p.coneSpacingWorld, 0.0, 10.0);
    if (p.needleRadiusWorld >= p.needleLengthWorld) needles.fail("radius", "must be less than the needle length");
    needles.done();
    p.heightWorld = r.number("height", p.heightWorld, 0.0, 500.0);
    p.needle = readMaterial(r.object("needle_material"), p.needle);
    p.bark = readMaterial(r.object("bark_material"), p.bark);
    if (r.has("bark_upper")) {
        const JsonReader u = r.object("bark_upper");
        TreePrototype::BarkUpper b;
        b.diffuse = u.vec3("diffuse", p.bark.diffuse, 0.0, 1.0);
        b.from = u.number("from", b.from, 0.0, 1.0);
        b.to = u.number("to", b.from, 0.0, 1.0);
        if (b.to < b.from) u.fail("to", "must not be less than from (" + std::to_string(b.from) + ")");
        u.done();
        p.barkUpper = b;
    }
    r.done();
    return p;
}

} // namespace

Scene parseScene(const std::string& text, const std::string& fileName, const fs::path& baseDir) {
    const nlohmann::json root = parseJsonText(text, fileName);
    const JsonReader r(root, fileName, "");
    Scene s;
    s.file = fileName;
    s.contentHash = fnv1aHex(text);
    s.seed = static_cast<std::uint64_t>(r.integer("seed", 1, 0, 2147483647));
    s.camera = readCamera(r.object("camera"));

    const JsonReader image = r.object("image");
    s.image.width = image.integer("width", s.image.width, 1, 16384);
    s.image.height = image.integer("height", s.image.height, 1, 16384);
    s.image.samplesPerPixel = image.integer("spp", s.image.samplesPerPixel, 1, 1024);
    image.done();

    const JsonReader t = r.object("terrain");
    s.terrain.mountains = t.integer("mountains", s.terrain.mountains, 1, 4096);
    s.terrain.subdivisions = t.integer("subdivisions", s.terrain.subdivisions, 0, 20);
    s.terrain.extentWorld = t.number("extent", s.terrain.extentWorld, 1.0, 1e6);
    s.terrain.heightWorld = t.number("height", s.terrain.heightWorld, 0.0, 1e5);
    s.terrain.seed = static_cast<std::uint64_t>(t.integer("seed", static_cast<int>(s.seed), 0, 2147483647));
    t.done();
    terrain::validate(s.terrain, fileName + ": terrain");

    const JsonReader lights = r.object("lights");
    if (lights.has("suns")) {
        s.lights.suns.clear();
        for (const JsonReader& sun : lights.array("suns")) {
            SunLight l;
            const glm::vec3 d = sun.vec3("direction", l.dirToLight, -1e3, 1e3);
            if (glm::length(d) < 1e-6f) sun.fail("direction", "must not be the zero vector");
            l.dirToLight = glm::normalize(d);
            l.color = sun.vec3("color", l.color, 0.0, 1e3);
            l.intensity = static_cast<float>(sun.number("intensity", l.intensity, 0.0, 1e3));
            if (sun.has("shadows")) {
                const JsonReader sh = sun.object("shadows");
                l.shadows.enabled = true;
                l.shadows.resolution = sh.integer("resolution", l.shadows.resolution, 64, 8192);
                sh.done();
            }
            sun.done();
            s.lights.suns.push_back(l);
        }
        if (s.lights.suns.size() > 4) lights.fail("suns", "at most 4 directional lights, got " + std::to_string(s.lights.suns.size()));
    }
    const JsonReader sky = lights.object("sky");
    s.lights.skyColor = sky.vec3("color", s.lights.skyColor, 0.0, 1e3);
    s.lights.skyIntensity = static_cast<float>(sky.number("intensity", s.lights.skyIntensity, 0.0, 1e3));
    s.lights.skyZenith = sky.vec3("zenith", s.lights.skyZenith, 0.0, 1e3);
    s.lights.skyHorizon = sky.vec3("horizon", s.lights.skyHorizon, 0.0, 1e3);
    s.lights.skyOcclusion = sky.boolean("occlusion", s.lights.skyOcclusion);
    sky.done();
    lights.done();

    if (r.has("atmosphere")) {
        const JsonReader a = r.object("atmosphere");
        s.atmosphere.enabled = true;
        s.atmosphere.densityPerWorld = a.number("density", s.atmosphere.densityPerWorld, 0.0, 1.0);
        s.atmosphere.heightFalloffPerWorld = a.number("height_falloff", s.atmosphere.heightFalloffPerWorld, 0.0, 1.0);
        s.atmosphere.color = a.vec3("color", s.lights.skyHorizon, 0.0, 1e3);
        a.done();
    }

    for (const JsonReader& p : r.array("prototypes")) s.prototypes.push_back(readPrototype(p, baseDir));
    for (size_t i = 0; i < s.prototypes.size(); ++i)
        for (size_t j = 0; j < i; ++j)
            if (s.prototypes[i].name == s.prototypes[j].name)
                r.fail("prototypes[" + std::to_string(i) + "].name", "duplicate prototype name '" + s.prototypes[i].name + "'");

    const JsonReader f = r.object("forest");
    s.forest.count = f.integer("count", 0, 0, 100000);
    s.forest.minSpacingWorld = f.number("min_spacing", s.forest.minSpacingWorld, 0.0, 1e5);
    if (f.has("altitude")) {
        const auto& a = f.raw("altitude");
        if (!a.is_array() || a.size() != 2 || !a[0].is_number() || !a[1].is_number())
            f.fail("altitude", "expected [min, max] in metres");
        s.forest.altitudeRange = {a[0].get<float>(), a[1].get<float>()};
        if (!(s.forest.altitudeRange.x <= s.forest.altitudeRange.y)) f.fail("altitude", "min must not exceed max");
    }
    s.forest.maxSlopeDegrees = f.number("max_slope", s.forest.maxSlopeDegrees, 0.0, 90.0);
    if (f.has("scale")) {
        const auto& a = f.raw("scale");
        if (!a.is_array() || a.size() != 2 || !a[0].is_number() || !a[1].is_number())
            f.fail("scale", "expected [min, max]");
        s.forest.scaleRange = {a[0].get<float>(), a[1].get<float>()};
        if (!(s.forest.scaleRange.x > 0 && s.forest.scaleRange.x <= s.forest.scaleRange.y && s.forest.scaleRange.y <= 100))
            f.fail("scale", "need 0 < min <= max <= 100");
    }
    if (f.has("prototypes")) {
        const auto& a = f.raw("prototypes");
        if (!a.is_array()) f.fail("prototypes", "expected an array of prototype names");
        for (size_t i = 0; i < a.size(); ++i) {
            if (!a[i].is_string()) f.fail("prototypes[" + std::to_string(i) + "]", "expected a prototype name");
            s.forest.prototypes.push_back(a[i].get<std::string>());
        }
    }
    for (const JsonReader& tr : f.array("trees")) {
        ExplicitTree e;
        e.prototype = tr.string("prototype", s.prototypes.empty() ? "" : s.prototypes[0].name);
        const auto& pos = tr.raw("position");
        if (!pos.is_array() || pos.size() != 2 || !pos[0].is_number() || !pos[1].is_number())
            tr.fail("position", "expected [x, z] in metres");
        e.positionXZ = {pos[0].get<float>(), pos[1].get<float>()};
        if (!std::isfinite(e.positionXZ.x) || !std::isfinite(e.positionXZ.y)) tr.fail("position", "must be finite");
        e.rotationDegrees = static_cast<float>(tr.number("rotation", 0.0, -3600.0, 3600.0));
        e.scale = static_cast<float>(tr.number("scale", 1.0, 1e-3, 100.0));
        tr.done();
        s.forest.trees.push_back(e);
    }
    f.done();
    auto knownPrototype = [&](const std::string& name) {
        for (const auto& p : s.prototypes) if (p.name == name) return true;
        return false;
    };
    for (size_t i = 0; i < s.forest.prototypes.size(); ++i)
        if (!knownPrototype(s.forest.prototypes[i]))
            f.fail("prototypes[" + std::to_string(i) + "]", "no prototype named '" + s.forest.prototypes[i] + "'");
    for (size_t i = 0; i < s.forest.trees.size(); ++i)
        if (!knownPrototype(s.forest.trees[i].prototype))
            f.fail("trees[" + std::to_string(i) + "].prototype", "no prototype named '" + s.forest.trees[i].prototype + "'");
    if ((s.forest.count > 0 || !s.forest.trees.empty()) && s.prototypes.empty())
        f.fail("count", "the forest has trees but the scene defines no prototypes");

    const JsonReader lod = r.object("lod");
    s.lod.level = lod.string("level", s.lod.level);
    if (s.lod.level != "auto" && s.lod.level != "0" && s.lod.level != "1" && s.lod.level != "2" && s.lod.level != "3" &&
        s.lod.level != "4")
        lod.fail("level", "expected \"auto\" or \"0\"..\"4\", got \"" + s.lod.level + "\"");
    s.lod.lim1World = lod.number("lim1", 0.0, 0.0, 1e6);
    s.lod.lim2World = lod.number("lim2", 0.0, 0.0, 1e6);
    if (s.lod.lim1World > 0 && s.lod.lim2World > 0 && s.lod.lim2World < s.lod.lim1World)
        lod.fail("lim2", "must not be less than lim1");
    s.lod.lim3World = lod.number("lim3", 0.0, 0.0, 1e6);
    if (s.lod.lim3World > 0 && s.lod.lim3World < std::max(s.lod.lim1World, s.lod.lim2World))
        lod.fail("lim3", "must not be less than lim1 and lim2");
    s.lod.fadeBand = lod.number("fade_band", s.lod.fadeBand, 0.0, 1.0);
    s.lod.twigSelfShadowing = lod.boolean("twig_self_shadowing", s.lod.twigSelfShadowing);
    s.lod.crownOcclusion = lod.string("crown_occlusion", s.lod.crownOcclusion);
    if (s.lod.crownOcclusion != "cull" && s.lod.crownOcclusion != "layer" && s.lod.crownOcclusion != "off")
        lod.fail("crown_occlusion", "expected \"cull\", \"layer\" or \"off\", got \"" + s.lod.crownOcclusion + "\"");
    s.lod.crownResolution = lod.number("crown_resolution", s.lod.crownResolution, kMinCrownResolution, 1.0);
    s.lod.footprintMarch = lod.boolean("footprint_march", s.lod.footprintMarch);
    s.lod.splatSubPixel = lod.boolean("splat_sub_pixel", s.lod.splatSubPixel);
    lod.done();

    r.done();
    return s;
}

Scene loadScene(const fs::path& file) {
    std::error_code ec;
    if (!fs::is_regular_file(file, ec)) throw InputError(file.string(), "scene file not found");
    std::ifstream in(file, std::ios::binary);
    if (!in) throw InputError(file.string(), "cannot read scene file");
    const auto size = fs::file_size(file, ec);
    if (ec || size > 16u * 1024 * 1024) throw InputError(file.string(), "scene file larger than 16 MiB");
    std::ostringstream ss;
    ss << in.rdbuf();
    return parseScene(ss.str(), file.string(), file.parent_path());
}

std::string sceneJsonWithLights(const std::string& originalJson, const std::string& fileName, const Scene& scene) {
    nlohmann::json root = parseJsonText(originalJson, fileName);
    if (!root.is_object()) throw InputError(fileName, "expected a JSON object at the top level");
    auto vec = [](glm::vec3 v) { return nlohmann::json::array({v.x, v.y, v.z}); };
    nlohmann::json& lights = root["lights"];
    if (!lights.is_object()) lights = nlohmann::json::object();
    nlohmann::json suns = nlohmann::json::array();
    for (const SunLight& l : scene.lights.suns) {
        nlohmann::json sun = {{"direction", vec(l.dirToLight)}, {"color", vec(l.color)}, {"intensity", l.intensity}};
        if (l.shadows.enabled) sun["shadows"] = {{"resolution", l.shadows.resolution}};
        suns.push_back(std::move(sun));
    }
    lights["suns"] = std::move(suns);
    nlohmann::json& sky = lights["sky"];
    if (!sky.is_object()) sky = nlohmann::json::object();
    sky["color"] = vec(scene.lights.skyColor);
    sky["intensity"] = scene.lights.skyIntensity;
    if (scene.lights.skyOcclusion) sky["occlusion"] = true;
    else sky.erase("occlusion");
    if (scene.atmosphere.enabled) {
        root["atmosphere"] = {{"density", scene.atmosphere.densityPerWorld},
                              {"height_falloff", scene.atmosphere.heightFalloffPerWorld},
                              {"color", vec(scene.atmosphere.color)}};
    } else {
        root.erase("atmosphere");
    }
    return root.dump(2) + "\n";
}

Scene loadDefaultScene() { return loadScene(defaultAssetsRoot() / "scenes" / "default.json"); }

} // namespace conifer::scene
