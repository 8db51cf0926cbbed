// Sky occlusion (issue #15, "Sky light"; docs/shadows.md, Sky occlusion), through a headless
// context: the per-prototype grid of sky visibility against a brute-force ray cast through the
// explicit needles and wood of the simple pine, the inside of a crown darker than its rim in
// the rendered image, the same occlusion of the sky's light at every level 0-4, the disk
// cache, and the scene key's validation.
#include "render/frame_renderer.hpp"
#include "render/lod_clusters.hpp"
#include "render/sky_occlusion.hpp"
#include "scene/scene.hpp"
#include "support/capped_cylinder.hpp"
#include "support/gl_suite.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <filesystem>
#include <glm/geometric.hpp>
#include <string>
#include <unistd.h>
#include <vector>

using namespace conifer;

namespace {

// The simple pine of single_simple_pine.json alone on flat ground; `sky` the lights.sky object.
std::string pineScene(const std::string& camera, const std::string& sunIntensity, const std::string& sky) {
    return R"({ "seed": 11, "camera": )" + camera + R"(,
      "terrain": { "mountains": 1, "subdivisions": 4, "extent": 40, "height": 0 },
      "lights": { "suns": [ { "direction": [-0.8, 0.55, -0.25], "intensity": )" + sunIntensity + R"( } ],
                  "sky": )" + sky + R"( },
      "prototypes": [ { "name": "simple_pine", "grammar": "simple_pine.lsys", "defines": { "BRANCHES": 16, "CONES": 40 },
          "needles": { "per_cone": 16, "length": 0.35, "radius": 0.0035, "angle": 45 } } ],
      "forest": { "trees": [ { "position": [0, 0], "rotation": 0 } ] } })";
}

// The explicit tree (tree space): every needle a true capped cylinder, every wood segment a
// capped cylinder of its mean radius; each with its bounding sphere for a quick rejection.
class ExplicitTree {
public:
    explicit ExplicitTree(const forest::TreeModel& m) {
        for (const forest::TwigPlacement& twig : m.twigs)
            for (const forest::Needle& n : forest::twigNeedles(m.cone, twig)) add(n.base, n.direction, n.radiusWorld, n.lengthWorld);
        for (const forest::BranchSegment& s : m.segments)
            if (s.lengthWorld > 0) add(s.base, s.axis, 0.5 * (s.radiusBaseWorld + s.radiusTopWorld), s.lengthWorld);
    }
    // Whether the ray from P along unit d meets any cylinder ahead of P.
    bool blocked(glm::dvec3 P, glm::dvec3 d) const {
        for (const Cylinder& c : cylinders_) {
            const glm::dvec3 v = c.centre - P;
            const double along = glm::dot(v, d);
            if (along < -c.bound) continue;
            if (glm::dot(v, v) - along * along > c.bound * c.bound) continue;
            conifer::testing::CylinderInterval hit;
            if (conifer::testing::cappedCylinderInterval(c.base, c.axis, c.radius, c.length, P, d, hit) && hit.exit > 0)
                return true;
        }
        return false;
    }
    // The definition of S: (1/pi) ∫ (ray unblocked) cos(theta) dw over the upper hemisphere, by
    // rings x azimuths cosine-weighted strata (a much finer rule than the table's 8 x 16).
    double skyVisibility(glm::dvec3 P, int rings, int azimuths) const {
        int open = 0;
        for (int i = 0; i < rings; ++i) {
            const double r2 = (i + 0.5) / rings, sinTheta = std::sqrt(r2), cosTheta = std::sqrt(1 - r2);
            for (int j = 0; j < azimuths; ++j) {
                const double az = 2 * M_PI * (j + 0.5 + 0.37 * i) / azimuths;
                open += !blocked(P, {sinTheta * std::cos(az), cosTheta, sinTheta * std::sin(az)});
            }
        }
        return double(open) / (rings * azimuths);
    }
    std::size_t size() const { return cylinders_.size(); }

private:
    struct Cylinder {
        glm::dvec3 base, axis, centre;
        double radius, length, bound;
    };
    void add(glm::dvec3 base, glm::dvec3 axis, double r, double l) {
        cylinders_.push_back({base, axis, base + 0.5 * l * axis, r, l, 0.5 * l + r});
    }
    std::vector<Cylinder> cylinders_;
};

// A private cache folder for one test (removed after it), so a run never reads another's grid.
struct TempCacheDir {
    std::filesystem::path dir;
    TempCacheDir() : dir(std::filesystem::temp_directory_path() / ("conifer-sky-test-" + std::to_string(::getpid()))) {
        std::filesystem::remove_all(dir);
    }
    ~TempCacheDir() {
        std::error_code ec;
        std::filesystem::remove_all(dir, ec);
    }
};

class SkyOcclusionGl : public conifer::testing::GlSuite {};

// Σ of the red, green and blue of an image (the tree's premultiplied light over a black sky).
double imageSum(const image::LinearImage& img) {
    double s = 0;
    for (std::size_t i = 0; i < img.rgba.size(); i += 4) s += img.rgba[i] + img.rgba[i + 1] + img.rgba[i + 2];
    return s;
}

} // namespace

// The grid against the definition of S evaluated through the explicit needles: at points
// above the crown, at its rim, inside it near the trunk, and under it.
TEST_F(SkyOcclusionGl, VisibilityMatchesRayCastThroughExplicitNeedles) {
    const scene::Scene s = scene::parseScene(pineScene(R"({ "eye": [0, 5, 20], "target": [0, 5, 0] })", "2",
                                                       R"({ "occlusion": true })"),
                                             "sky.json", scene::defaultAssetsRoot() / "scenes");
    const world::World world = world::buildWorld(s);
    render::NeedleTableCache tables{render::defaultTableCacheDir()};
    TempCacheDir cache;
    const render::SkyOcclusion sky(*shaders_, world, tables, cache.dir);
    ASSERT_EQ(sky.computed(), 1);
    const forest::TreeModel& m = world.prototypes[0].model;
    const ExplicitTree tree(m);
    const glm::dvec3 lo = m.bounds.min, hi = m.bounds.max;
    const double radius = 0.5 * std::max(hi.x - lo.x, hi.z - lo.z), height = hi.y - lo.y;
    // S of the medium is a mean over a neighbourhood: one point just under a twig sees much
    // less sky than one 10 cm away (single points differ from the grid by up to ±0.4). So S is
    // compared as the mean over kPoints points of a region of the crown (cylindrical shells
    // about the trunk), the reference and the grid at the same points.
    struct Region {
        const char* name;
        double r0, r1, y0, y1; // radius (of the crown's) and height (of the tree's) ranges
    };
    const Region regions[] = {
        {"above the crown", 0.0, 0.3, 1.02, 1.08},
        {"rim, 85-95 % of the radius", 0.85, 0.95, 0.3, 0.7},
        {"middle, 45-65 % of the radius", 0.45, 0.65, 0.3, 0.7},
        {"core, 10-35 % of the radius", 0.10, 0.35, 0.25, 0.75},
        {"under the crown", 0.3, 0.9, 0.0, 0.05},
    };
    const int kPoints = std::getenv("CONIFER_SKY_POINTS") ? std::atoi(std::getenv("CONIFER_SKY_POINTS")) : 16;
    double worst = 0, S[5] = {0, 0, 0, 0, 0}, Sref[5] = {0, 0, 0, 0, 0};
    for (int g = 0; g < 5; ++g) {
        const Region& r = regions[g];
        for (int k = 0; k < kPoints; ++k) {
            // An additive-recurrence (R3) sequence over the region: radius (area-uniform), azimuth, height.
            const double u = std::fmod(0.5 + k * 0.8191725134, 1.0), v = std::fmod(0.5 + k * 0.6710436067, 1.0),
                         w = std::fmod(0.5 + k * 0.5497004779, 1.0);
            const double rr = radius * std::sqrt(r.r0 * r.r0 + u * (r.r1 * r.r1 - r.r0 * r.r0)), az = 2 * M_PI * v;
            const glm::dvec3 p(rr * std::cos(az), lo.y + height * (r.y0 + w * (r.y1 - r.y0)), rr * std::sin(az));
            Sref[g] += tree.skyVisibility(p, 8, 24) / kPoints;
            S[g] += sky.grid(0).at(glm::vec3(p)) / kPoints;
        }
        std::printf("[sky] %-32s mean S over %d points: grid %.3f, ray cast through %zu explicit cylinders %.3f, difference %+.3f\n",
                    r.name, kPoints, S[g], tree.size(), Sref[g], S[g] - Sref[g]);
        worst = std::max(worst, std::abs(S[g] - Sref[g]));
        EXPECT_LE(std::abs(S[g] - Sref[g]), 0.04) << r.name; // measured: 0.012 at worst (docs/shadows.md)
    }
    std::printf("[sky] worst |S grid - S ray cast| %.3f; mean S over twigs %.3f, wood %.3f\n", worst, sky.grid(0).meanTwig,
                sky.grid(0).meanWood);
    EXPECT_LT(S[3], S[1] - 0.2) << "the core of the crown must see less sky than its rim";
    EXPECT_LT(Sref[3], Sref[1] - 0.2) << "the reference: the core darker than the rim";
    EXPECT_GT(sky.grid(0).at(glm::vec3(0, hi.y + 0.3, 0)), 0.97) << "above the crown the sky is open";
}

// The disk cache: a second build reads the grid the first wrote, bit for bit; a truncated file
// is computed again; a changed tree is a different key.
TEST_F(SkyOcclusionGl, GridIsCachedOnDiskAndKeyedByTheTree) {
    const scene::Scene s = scene::parseScene(pineScene(R"({ "eye": [0, 5, 20], "target": [0, 5, 0] })", "2",
                                                       R"({ "occlusion": true })"),
                                             "sky.json", scene::defaultAssetsRoot() / "scenes");
    const world::World world = world::buildWorld(s);
    render::NeedleTableCache tables{render::defaultTableCacheDir()};
    TempCacheDir cache;
    const render::SkyOcclusion first(*shaders_, world, tables, cache.dir);
    const render::SkyOcclusion second(*shaders_, world, tables, cache.dir);
    EXPECT_EQ(first.computed(), 1);
    EXPECT_EQ(second.computed(), 0);
    EXPECT_EQ(second.diskHits(), 1);
    EXPECT_EQ(first.grid(0).visibility, second.grid(0).visibility);
    EXPECT_EQ(first.grid(0).meanTwig, second.grid(0).meanTwig);
    std::printf("[sky] grid built in %.0f ms, read from the disk in %.1f ms\n", first.buildMs(), second.buildMs());
    // A truncated or foreign file under the name is not read: the grid is computed again (and
    // the file rewritten), the same bits.
    for (const auto& entry : std::filesystem::directory_iterator(cache.dir)) {
        if (entry.path().filename().string().rfind("sky-visibility-", 0) != 0) continue;
        std::filesystem::resize_file(entry.path(), std::filesystem::file_size(entry.path()) / 2);
    }
    const render::SkyOcclusion third(*shaders_, world, tables, cache.dir);
    EXPECT_EQ(third.computed(), 1);
    EXPECT_EQ(third.grid(0).visibility, first.grid(0).visibility);
    const render::SkyOcclusion fourth(*shaders_, world, tables, cache.dir);
    EXPECT_EQ(fourth.diskHits(), 1) << "the file was not rewritten";
    scene::Scene other = s;
    other.prototypes[0].defines["BRANCHES"] = 12;
    const world::World otherWorld = world::buildWorld(other);
    EXPECT_NE(render::skyVisibilityKey(otherWorld.prototypes[0].model), render::skyVisibilityKey(world.prototypes[0].model));
}

// Only the sky lights the pine (sun 0, black background, seen from below against the sky):
// the rendered tree with occlusion over the same without, per level, must be the same
// fraction at every level (the consistency of the occluded sky term, levels 0-4), and the
// trunk's column of the crown darker than its rim in the image.
TEST_F(SkyOcclusionGl, OccludedSkyLightIsConsistentAcrossLevelsAndDarkerInside) {
    const std::string camera = R"({ "eye": [0, 0.5, 17], "target": [0, 8, 0], "fov": 45 })";
    const std::string black = R"("color": [1, 1, 1], "intensity": 1, "zenith": [0, 0, 0], "horizon": [0, 0, 0])";
    const auto root = scene::defaultAssetsRoot() / "scenes";
    const scene::Scene on = scene::parseScene(pineScene(camera, "0", "{ " + black + R"(, "occlusion": true })"), "on.json", root);
    const scene::Scene off = scene::parseScene(pineScene(camera, "0", "{ " + black + " }"), "off.json", root);
    render::FrameRenderer a(*shaders_, on), b(*shaders_, off);
    ASSERT_NE(a.skyOcclusion(), nullptr);
    ASSERT_EQ(b.skyOcclusion(), nullptr);
    const int w = 160, h = 200;
    render::RenderTarget target(w, h);
    double ratio[5] = {0, 0, 0, 0, 0}, light[5] = {0, 0, 0, 0, 0};
    image::LinearImage level0On, level0Off;
    for (int level = 0; level <= 4; ++level) {
        scene::LodSettings lod = on.lod;
        lod.level = std::to_string(level);
        a.setLod(lod);
        b.setLod(lod);
        // Supersampled by jittered frames (level 0's needles are thinner than a pixel).
        double sumOn = 0, sumOff = 0;
        for (int j = 0; j < 2; ++j) {
            const glm::vec2 jitter(j * 0.5f - 0.25f, j * 0.5f - 0.25f);
            a.render(render::sceneCamera(on), target, jitter);
            const image::LinearImage imgOn = target.read();
            b.render(render::sceneCamera(off), target, jitter);
            const image::LinearImage imgOff = target.read();
            sumOn += imageSum(imgOn);
            sumOff += imageSum(imgOff);
            if (level == 0 && j == 0) {
                level0On = imgOn;
                level0Off = imgOff;
            }
        }
        ratio[level] = sumOn / sumOff;
        light[level] = sumOn;
        std::printf("[sky] level %d: the tree's sky light with occlusion %.4f of without (sum %.1f, level 0's %+.1f %%)\n", level,
                    ratio[level], sumOn, 100 * (sumOn / light[0] - 1));
    }
    for (int level = 1; level <= 4; ++level)
        EXPECT_NEAR(ratio[level] / ratio[0], 1.0, 0.05) << "level " << level << " occludes the sky unlike level 0";
    EXPECT_LT(ratio[0], 0.9) << "the occlusion must darken the tree";

    // The image: per column of the crown, the occluded over the unoccluded light; the trunk's
    // columns (the middle fifth of the crown's width) against its outer fifths.
    int left = w, right = -1;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            if (level0Off.rgba[4 * (static_cast<std::size_t>(y) * w + x) + 1] > 0) {
                left = std::min(left, x);
                right = std::max(right, x);
            }
    ASSERT_GT(right - left, 20);
    auto band = [&](double from, double to) {
        double sOn = 0, sOff = 0;
        for (int y = 0; y < h; ++y)
            for (int x = left + static_cast<int>(from * (right - left)); x <= left + static_cast<int>(to * (right - left)); ++x) {
                const std::size_t i = 4 * (static_cast<std::size_t>(y) * w + x) + 1;
                sOn += level0On.rgba[i];
                sOff += level0Off.rgba[i];
            }
        return sOn / std::max(sOff, 1e-12);
    };
    const double middle = band(0.4, 0.6), rim = 0.5 * (band(0.0, 0.2) + band(0.8, 1.0));
    std::printf("[sky] level 0 image: occluded / unoccluded sky light, crown's middle fifth %.3f, outer fifths %.3f\n", middle,
                rim);
    EXPECT_LT(middle, rim - 0.05) << "the middle of the crown must be darker than its rim";
}

// The scene key: a boolean, validated with the file and key path.
TEST(SkyOcclusionScene, KeyIsValidatedAndSaved) {
    const auto root = scene::defaultAssetsRoot() / "scenes";
    const std::string camera = R"({ "eye": [0, 5, 20], "target": [0, 5, 0] })";
    EXPECT_TRUE(scene::parseScene(pineScene(camera, "2", R"({ "occlusion": true })"), "a.json", root).lights.skyOcclusion);
    EXPECT_FALSE(scene::parseScene(pineScene(camera, "2", "{ }"), "a.json", root).lights.skyOcclusion);
    try {
        scene::parseScene(pineScene(camera, "2", R"({ "occlusion": "yes" })"), "bad.json", root);
        ADD_FAILURE() << "a string for lights.sky.occlusion was accepted";
    } catch (const std::exception& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("bad.json"), std::string::npos) << what;
        EXPECT_NE(what.find("occlusion"), std::string::npos) << what;
    }
    const std::string text = pineScene(camera, "2", R"({ "occlusion": true })");
    const scene::Scene s = scene::parseScene(text, "a.json", root);
    const std::string saved = scene::sceneJsonWithLights(text, "a.json", s);
    EXPECT_TRUE(scene::parseScene(saved, "a.json", root).lights.skyOcclusion);
    scene::Scene without = s;
    without.lights.skyOcclusion = false;
    EXPECT_FALSE(scene::parseScene(scene::sceneJsonWithLights(text, "a.json", without), "a.json", root).lights.skyOcclusion);
}
