// Level 4's per-prototype tables on disk and in memory (render/tree_volume_cache.hpp), through
// a headless context (LodTreeCacheGl): a second build from the disk gives the same tables,
// bit for bit, and the same image; a truncated, corrupted or foreign file is recomputed and
// rewritten; the key holds what the tables depend on and nothing the draw alone reads; one
// process computes a prototype's tables once for the eye's view, the sun's and the sky grid.
// And the other start-up saving beside it: level 1's needle strips are built only where level 1
// may be drawn, without changing any image.
#include "gl/shader_library.hpp"
#include "render/frame_renderer.hpp"
#include "render/lod_pass.hpp"
#include "render/lod_tree.hpp"
#include "render/offscreen.hpp"
#include "render/render_target.hpp"
#include "render/table_cache.hpp"
#include "render/tree_volume_cache.hpp"
#include "scene/scene.hpp"
#include "world/world.hpp"

#include "support/gl_suite.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>
#include <vector>

using namespace conifer;

namespace {

// A small pine (8 whorls): its tables take a fraction of a second on llvmpipe. With a
// shadowed sun and sky occlusion, so that all three users of the tables are built. The
// needles of tests/shadow's pine: their needle tables are usually in the user's cache.
std::string pineScene(int branches, float needleShininess, float barkRed) {
    return R"({ "seed": 11, "camera": { "eye": [0, 4, 60], "target": [0, 4, 0], "fov": 20 },
      "image": { "width": 48, "height": 48 },
      "terrain": { "mountains": 1, "subdivisions": 2, "extent": 200, "height": 0 },
      "lights": { "suns": [ { "direction": [0.5, 0.7, 0.6], "intensity": 2.8, "shadows": { "resolution": 256 } } ],
                  "sky": { "color": [0.55, 0.68, 0.9], "intensity": 0.5, "occlusion": true } },
      "lod": { "level": "4" },
      "prototypes": [ { "name": "pine", "grammar": "simple_pine.lsys", "defines": { "BRANCHES": )" +
           std::to_string(branches) + R"(, "CONES": 24 },
          "needles": { "per_cone": 16, "length": 0.35, "radius": 0.0035, "angle": 45 },
          "needle_material": { "diffuse": [0.09, 0.22, 0.06], "specular": [0.06, 0.06, 0.05], "shininess": )" +
           std::to_string(needleShininess) + R"( },
          "bark_material": { "diffuse": [)" + std::to_string(barkRed) + R"(, 0.2, 0.1], "specular": [0.02, 0.02, 0.02], "shininess": 8 } } ],
      "forest": { "trees": [ { "prototype": "pine", "position": [0, 0], "rotation": 20 } ] } })";
}

scene::Scene parse(const std::string& text) {
    return scene::parseScene(text, "lod_tree_cache.json", CONIFER_TEST_SCENES "/../grammars");
}

// A fresh folder, removed at the end; CONIFER_CACHE_DIR points at it meanwhile (the
// FrameRenderer's caches read it), restored after.
struct TempCacheDir {
    std::filesystem::path dir;
    std::string previous;
    bool hadPrevious = false;
    // from: the folder whose needle and twig-light tables (not level 4's, not the sky grids)
    // are copied in first, so that only what is tested here is computed (a test of seconds).
    explicit TempCacheDir(const std::filesystem::path& from = {})
        : dir(std::filesystem::temp_directory_path() /
              ("conifer-lod4-cache-" + std::to_string(::getpid()) + "-" +
               std::to_string(std::chrono::steady_clock::now().time_since_epoch().count()))) {
        std::filesystem::remove_all(dir);
        if (const char* p = std::getenv("CONIFER_CACHE_DIR")) {
            previous = p;
            hadPrevious = true;
        }
        ::setenv("CONIFER_CACHE_DIR", dir.c_str(), 1);
        std::error_code ec;
        std::filesystem::create_directories(dir, ec);
        if (from.empty() || !std::filesystem::is_directory(from, ec)) return;
        for (const auto& e : std::filesystem::directory_iterator(from, ec)) {
            const std::string name = e.path().filename().string();
            for (const char* prefix : {"needle-tables-", "needle-strips-", "twig-light-"})
                if (name.rfind(prefix, 0) == 0 && name.size() > 4 && name.substr(name.size() - 4) == ".bin")
                    std::filesystem::copy_file(e.path(), dir / name, ec);
        }
    }
    ~TempCacheDir() {
        if (hadPrevious) ::setenv("CONIFER_CACHE_DIR", previous.c_str(), 1);
        else ::unsetenv("CONIFER_CACHE_DIR");
        std::error_code ec;
        std::filesystem::remove_all(dir, ec);
    }
    std::vector<std::filesystem::path> treeFiles() const {
        std::vector<std::filesystem::path> out;
        for (const auto& e : std::filesystem::directory_iterator(dir))
            if (e.path().filename().string().rfind("tree-volume-", 0) == 0) out.push_back(e.path());
        return out;
    }
};

// The level-4 inputs of prototype 0 as LodPass makes them (the needle tables from `tables`).
render::TreeVolumeInputs inputsOf(const world::World& w, render::NeedleTableCache& tables) {
    const world::Prototype& p = w.prototypes[0];
    const render::NeedleTables& t = tables.get(p.model.cone.params);
    return {&p.model, p.needle, p.bark, t.coneUnion, t.twigOverlap};
}

void expectSameTables(const render::TreeVolumeTables& a, const render::TreeVolumeTables& b, const char* what) {
    EXPECT_EQ(a.grid.size, b.grid.size) << what;
    EXPECT_EQ(a.grid.min, b.grid.min) << what;
    EXPECT_EQ(a.grid.max, b.grid.max) << what;
    EXPECT_EQ(a.grid.cellWorld, b.grid.cellWorld) << what;
    EXPECT_EQ(a.elements, b.elements) << what;
    EXPECT_TRUE(a.grid.density == b.grid.density) << what;
    EXPECT_TRUE(a.directionTable == b.directionTable) << what;
    EXPECT_TRUE(a.opacityTable == b.opacityTable) << what;
    EXPECT_TRUE(a.lightTable == b.lightTable) << what;
    EXPECT_TRUE(a.layeredCoverage == b.layeredCoverage) << what;
    EXPECT_TRUE(a.clumping == b.clumping) << what;
}

class LodTreeCacheGl : public conifer::testing::GlSuite {};

} // namespace

// Computed, then read back from the disk bit for bit; the same as a computation without any
// cache; a truncated, corrupted (same size) or foreign file is not read, but recomputed and
// rewritten.
TEST_F(LodTreeCacheGl, TablesReadBackBitIdenticalAndBadFilesAreRecomputed) {
    render::NeedleTableCache needles(render::defaultTableCacheDir()); // the user's, before the swap
    const TempCacheDir cache;
    const scene::Scene s = parse(pineScene(8, 24, 0.3f));
    const world::World w = world::buildWorld(s);
    const render::TreeVolumeInputs in = inputsOf(w, needles);

    render::TreeVolumeTableCache first(cache.dir);
    const render::TreeVolumeTables computed = first.get(*shaders_, in);
    EXPECT_EQ(first.computed(), 1);
    first.get(*shaders_, in);
    EXPECT_EQ(first.memoryHits(), 1) << "a second pass of this process shares the tables";
    EXPECT_EQ(first.computed(), 1);
    ASSERT_EQ(cache.treeFiles().size(), 1u);
    EXPECT_GT(computed.elements, 0);
    EXPECT_GT(computed.grid.integral().x, 0.0);

    // Without a cache: the same computation, the same bits (the GPU steps are deterministic).
    {
        const render::TreeVolumeTablePrograms programs(*shaders_);
        expectSameTables(render::computeTreeVolumeTables(programs, in), computed, "computed again");
    }
    render::TreeVolumeTableCache second(cache.dir);
    const render::TreeVolumeTables& read = second.get(*shaders_, in);
    EXPECT_EQ(second.diskHits(), 1);
    EXPECT_EQ(second.computed(), 0);
    expectSameTables(read, computed, "from the disk");
    std::printf("[lod4] tables of %d elements computed in %.0f ms, read from the disk in %.1f ms (%lld bytes)\n",
                computed.elements, first.milliseconds() / 2, second.milliseconds(),
                static_cast<long long>(std::filesystem::file_size(cache.treeFiles()[0])));

    const std::filesystem::path file = cache.treeFiles()[0];
    const auto size = std::filesystem::file_size(file);
    auto corrupt = [&](const char* what, auto&& damage) {
        damage();
        render::TreeVolumeTableCache c(cache.dir);
        expectSameTables(c.get(*shaders_, in), computed, what);
        EXPECT_EQ(c.computed(), 1) << what << ": not recomputed";
        EXPECT_EQ(c.diskHits(), 0) << what << ": read";
        render::TreeVolumeTableCache after(cache.dir);
        after.get(*shaders_, in);
        EXPECT_EQ(after.diskHits(), 1) << what << ": the file was not rewritten";
        EXPECT_EQ(std::filesystem::file_size(file), size) << what;
    };
    corrupt("truncated", [&] { std::filesystem::resize_file(file, size / 2); });
    corrupt("one byte flipped in the payload", [&] {
        std::fstream f(file, std::ios::in | std::ios::out | std::ios::binary);
        f.seekg(static_cast<std::streamoff>(size - 100));
        char c = 0;
        f.read(&c, 1);
        c = static_cast<char>(c ^ 0x10);
        f.seekp(static_cast<std::streamoff>(size - 100));
        f.write(&c, 1);
    });
    corrupt("a byte appended", [&] {
        std::ofstream f(file, std::ios::app | std::ios::binary);
        f.put('x');
    });
    corrupt("another key under the name", [&] {
        std::ifstream f(file, std::ios::binary);
        std::string key;
        std::getline(f, key);
        const std::string rest((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
        f.close();
        key[key.size() / 2] = key[key.size() / 2] == 'a' ? 'b' : 'a';
        std::ofstream o(file, std::ios::binary | std::ios::trunc);
        o << key << '\n' << rest;
    });
    corrupt("an empty file", [&] { std::ofstream(file, std::ios::binary | std::ios::trunc); });
}

// The key changes with the tree, the needle tables, the needle and bark shininess (the
// light table), and not with the bark's colour (a uniform of the draw).
TEST_F(LodTreeCacheGl, KeyHoldsWhatTheTablesDependOn) {
    render::NeedleTableCache needles(render::defaultTableCacheDir());
    const TempCacheDir cache;
    const std::string env = render::treeVolumeTablesEnvironment(*shaders_);
    EXPECT_NE(env.find("renderer "), std::string::npos);
    auto keyOf = [&](int branches, float shininess, float barkRed) {
        const world::World w = world::buildWorld(parse(pineScene(branches, shininess, barkRed)));
        return render::treeVolumeTablesKey(inputsOf(w, needles), env);
    };
    const std::string base = keyOf(8, 24, 0.3f);
    EXPECT_EQ(base, keyOf(8, 24, 0.3f)) << "the same tree, the same key";
    EXPECT_EQ(base, keyOf(8, 24, 0.5f)) << "the bark's diffuse colour is not in the tables";
    EXPECT_NE(base, keyOf(9, 24, 0.3f)) << "another tree";
    EXPECT_NE(base, keyOf(8, 30, 0.3f)) << "the needles' shininess enters the light table";
    EXPECT_EQ(base.find('\n'), std::string::npos);
    EXPECT_NE(base.find("v" + std::to_string(render::kTreeVolumeTablesVersion) + ";"), std::string::npos);
    const world::World w = world::buildWorld(parse(pineScene(8, 24, 0.3f)));
    render::TreeVolumeInputs in = inputsOf(w, needles);
    in.bark.shininess += 1;
    EXPECT_NE(render::treeVolumeTablesKey(in, env), base) << "the bark's shininess enters the light table";
    in = inputsOf(w, needles);
    in.coneUnion[3] = std::nextafter(in.coneUnion[3], 2.0f);
    EXPECT_NE(render::treeVolumeTablesKey(in, env), base) << "the needle tables enter the coverage";
    EXPECT_NE(render::treeVolumeTablesKey(inputsOf(w, needles), env + "x"), base) << "the shaders and the driver";
}

// A renderer at level 4 with a shadowed sun and sky occlusion computes the prototype's tables
// once (the sky grid, the eye's view and the sun's view share them); a second renderer reads
// them from the disk and draws the same image, pixel for pixel.
TEST_F(LodTreeCacheGl, OneComputationPerProcessAndTheSameImageFromTheDisk) {
    const TempCacheDir cache(render::defaultTableCacheDir());
    const scene::Scene s = parse(pineScene(8, 24, 0.3f));
    render::RenderTarget target(s.image.width, s.image.height);
    render::FrameRenderer cold(*shaders_, s);
    cold.setLod(s.lod);
    cold.render(render::sceneCamera(s), target);
    const image::LinearImage coldImage = target.read();
    const render::TreeVolumeTableCache& a = cold.tableCache().treeVolumes();
    std::printf("[lod4] cold renderer: tables computed %d, shared %d, from disk %d, %.0f ms\n", a.computed(),
                a.memoryHits(), a.diskHits(), a.milliseconds());
    EXPECT_EQ(a.computed(), 1);
    EXPECT_EQ(a.diskHits(), 0);
    EXPECT_GE(a.memoryHits(), 2) << "the sky grid, the eye's view and the sun's view share one computation";
    ASSERT_NE(cold.skyOcclusion(), nullptr);
    EXPECT_GT(cold.stats().treesPerLevel[4], 0u);

    render::FrameRenderer warm(*shaders_, s);
    warm.setLod(s.lod);
    warm.render(render::sceneCamera(s), target);
    const image::LinearImage warmImage = target.read();
    const render::TreeVolumeTableCache& b = warm.tableCache().treeVolumes();
    std::printf("[lod4] warm renderer: tables computed %d, shared %d, from disk %d, %.1f ms\n", b.computed(),
                b.memoryHits(), b.diskHits(), b.milliseconds());
    EXPECT_EQ(b.computed(), 0);
    // The sky grid came from its own file: the eye's pass reads the tables, the sun's shares them.
    EXPECT_EQ(b.diskHits(), 1);
    ASSERT_EQ(coldImage.rgba.size(), warmImage.rgba.size());
    EXPECT_TRUE(coldImage.rgba == warmImage.rgba) << "the image from the cached tables differs";
    // The tree is in the picture: pixels far from the background's (the top-left corner).
    int tree = 0;
    for (std::size_t i = 0; i < coldImage.rgba.size(); i += 4)
        tree += std::abs(coldImage.rgba[i + 1] - coldImage.rgba[1]) > 0.05f ? 1 : 0;
    EXPECT_GT(tree, 50) << "the level-4 tree covers too few pixels for the comparison to mean anything";
}

// Level 1's needle strips (and their 26 orders) are built only for auto or a forced level 1:
// a renderer forced to level 3 draws the same image without them as one that built them, and
// asked for level 1 afterwards it builds them and draws what a renderer that had them draws.
TEST_F(LodTreeCacheGl, NeedleStripsOnlyWhereLevel1MayBeDrawn) {
    const scene::Scene s = parse(pineScene(8, 24, 0.3f));
    scene::LodSettings lod = s.lod;
    auto at = [&](render::FrameRenderer& r, const char* level) {
        lod.level = level;
        r.setLod(lod);
        render::RenderTarget target(s.image.width, s.image.height);
        r.render(render::sceneCamera(s), target);
        return target.read();
    };
    render::FrameRenderer with(*shaders_, s), without(*shaders_, s);
    at(with, "auto");
    ASSERT_NE(with.lodPass(), nullptr);
    EXPECT_TRUE(with.lodPass()->hasNeedleStrips());
    const image::LinearImage level3With = at(with, "3");
    EXPECT_TRUE(with.lodPass()->hasNeedleStrips()) << "a pass that has them is kept";
    const image::LinearImage level3Without = at(without, "3");
    EXPECT_FALSE(without.lodPass()->hasNeedleStrips());
    std::printf("[lod1] level pass with needle strips %lld bytes, without %lld bytes\n",
                static_cast<long long>(with.lodPass()->geometryBytes()),
                static_cast<long long>(without.lodPass()->geometryBytes()));
    EXPECT_LT(without.lodPass()->geometryBytes(), with.lodPass()->geometryBytes());
    EXPECT_TRUE(level3With.rgba == level3Without.rgba) << "level 3 drawn differently without the needle strips";
    const image::LinearImage level1With = at(with, "1");
    const image::LinearImage level1Without = at(without, "1");
    EXPECT_TRUE(without.lodPass()->hasNeedleStrips()) << "level 1 asked for: rebuilt with them";
    EXPECT_GT(without.stats().needleStrips, 0u);
    EXPECT_TRUE(level1With.rgba == level1Without.rgba);
    EXPECT_FALSE(level1With.rgba == level3With.rgba) << "levels 1 and 3 must differ for the test to mean anything";
}
