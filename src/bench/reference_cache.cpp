#include "bench/reference_cache.hpp"

#include "core/error.hpp"
#include "gl/shader_library.hpp"
#include "render/tree_pass.hpp"

#include <algorithm>
#include <cstdio>
#include <vector>
#include <fstream>
#include <sstream>

namespace conifer::bench {

namespace {

constexpr const char* kKeyMetadata = "conifer:bench_reference_key";

std::string fileBytes(const std::filesystem::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

// Exact decimal of a float (9 significant digits round-trip binary32).
std::string exact(float v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.9g", static_cast<double>(v));
    return buf;
}

// What level 0 draws with: its shaders' sources (a change to them or to what they include
// invalidates the cached references) and its prism.
std::string level0Fingerprint() {
    const std::filesystem::path glsl = gl::defaultGlslRoot();
    std::string sources;
    for (const char* f : {"tree/needle_explicit.vert", "tree/branch.vert", "tree/phong_surface.frag",
                          "tree/tree_instances.glsl", "lib/phong.glsl", "lib/shading_common.glsl", "lib/frame.glsl", "lib/bark.glsl",
                          "sky.frag", "terrain.vert", "terrain.frag"})
        sources += fileBytes(glsl / f);
    std::ostringstream k;
    k << "shaders " << scene::fnv1aHex(sources) << "; prism " << render::kNeedleSides << "/" << render::kWoodSides
      << " sides, mean-width corners";
    return k.str();
}

// Every shader source under glsl/, in path order: a reference at a level other than 0 depends
// on that level's shaders and on the tables built from them.
std::string allShadersFingerprint() {
    const std::filesystem::path glsl = gl::defaultGlslRoot();
    std::vector<std::filesystem::path> files;
    for (const auto& e : std::filesystem::recursive_directory_iterator(glsl))
        if (e.is_regular_file()) files.push_back(e.path());
    std::sort(files.begin(), files.end());
    std::string sources;
    for (const auto& f : files) sources += std::filesystem::relative(f, glsl).generic_string() + "\n" + fileBytes(f);
    return scene::fnv1aHex(sources);
}

} // namespace

std::string referenceKey(const scene::Scene& scene, const render::CameraView& camera, int width, int height,
                         int samplesPerPixel, const std::string& glRenderer, const std::string& level) {
    std::ostringstream k;
    k << "conifer-bench-reference v1; scene " << scene.contentHash;
    for (const scene::TreePrototype& p : scene.prototypes)
        k << "; grammar " << p.grammar.filename().string() << " " << scene::fnv1aHex(fileBytes(p.grammar));
    k << "; eye " << exact(camera.eye.x) << "," << exact(camera.eye.y) << "," << exact(camera.eye.z)
      << "; target " << exact(camera.target.x) << "," << exact(camera.target.y) << "," << exact(camera.target.z)
      << "; fov " << exact(camera.fovYDegrees) << "; near " << exact(camera.nearWorld) << "; far "
      << exact(camera.farWorld) << "; size " << width << "x" << height << "; spp " << samplesPerPixel
      << "; level 0 (" << level0Fingerprint() << "); renderer " << glRenderer;
    if (level != "0") k << "; drawn at level " << level << " (all shaders " << allShadersFingerprint() << ")";
    return k.str();
}

std::filesystem::path ReferenceCache::pathFor(const std::string& key) const {
    return dir_ / (scene::fnv1aHex(key) + ".exr");
}

image::LinearImage ReferenceCache::get(const std::string& key, const std::function<image::LinearImage()>& render,
                                       bool* wasCached) {
    if (dir_.empty()) {
        ++misses_;
        if (wasCached) *wasCached = false;
        return render();
    }
    const std::filesystem::path file = pathFor(key);
    std::error_code ec;
    if (std::filesystem::is_regular_file(file, ec)) {
        try {
            const image::Metadata meta = image::readMetadata(file.string());
            const auto it = meta.find(kKeyMetadata);
            if (it != meta.end() && it->second == key) {
                ++hits_;
                if (wasCached) *wasCached = true;
                return image::readImage(file.string());
            }
        } catch (const InputError&) {
            // An unreadable cache file (truncated by a crash elsewhere) is rendered afresh.
        }
    }
    std::filesystem::create_directories(dir_, ec);
    if (ec) throw InputError(dir_.string(), "cannot create the reference cache folder: " + ec.message());
    const image::LinearImage fresh = render();
    image::writeImage(file.string(), fresh, {{"Software", "conifer 0.1.0"}, {kKeyMetadata, key}});
    ++misses_;
    if (wasCached) *wasCached = false;
    return image::readImage(file.string());
}

} // namespace conifer::bench
