#include "render/tree_volume_cache.hpp"

#include "core/atomic_file.hpp"

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>

#include <unistd.h>

#include "scene/scene.hpp" // fnv1aHex

namespace conifer::render {

namespace {

constexpr int kDirCells = kTreeDirAzimuth * kTreeDirCos;
constexpr int kLightCells = kTreeLightView * kTreeLightLight * kTreeLightAzimuth;
// A grid larger than this along an axis is not one this code writes (kTreeVolumeGridCells + 2
// along the largest extent): a file claiming it is corrupt.
constexpr int kMaxGridAxis = 4 * kTreeVolumeGridCells + 2;

std::uint64_t fnv1a(const void* data, std::size_t bytes, std::uint64_t h = 1469598103934665603ull) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < bytes; ++i) h = (h ^ p[i]) * 1099511628211ull;
    return h;
}

std::string hashHex(const void* data, std::size_t bytes) {
    return scene::fnv1aHex(std::string(static_cast<const char*>(data), bytes));
}

// The payload, in file order: (pointer, bytes) of each array after the fixed head.
struct Head {
    std::int32_t size[3];
    float min[3], max[3], cell;
    std::int32_t elements;
};

template <class F> void forEachArray(TreeVolumeTables& t, F&& f) {
    f(t.grid.density.data(), t.grid.density.size() * sizeof(glm::vec2));
    f(t.directionTable.data(), t.directionTable.size() * sizeof(glm::vec4));
    f(t.opacityTable.data(), t.opacityTable.size() * sizeof(glm::vec4));
    f(t.lightTable.data(), t.lightTable.size() * sizeof(glm::vec4));
    f(t.layeredCoverage.data(), t.layeredCoverage.size() * sizeof(double));
    f(t.clumping.data(), t.clumping.size() * sizeof(float));
}

} // namespace

std::string treeVolumeTablesEnvironment(const gl::ShaderLibrary& shaders) {
    std::string sources;
    for (const char* file : {"lod/tree_coverage.comp", "lod/tree_light.comp", "lod/tree_opacity.comp"})
        sources += shaders.preprocess(file).text;
    auto glString = [](GLenum name) {
        const auto* s = reinterpret_cast<const char*>(glGetString(name));
        return std::string(s ? s : "?");
    };
    std::string env = "glsl fnv " + scene::fnv1aHex(sources) + "; renderer " + glString(GL_RENDERER) + "; version " +
                      glString(GL_VERSION);
    for (char& c : env)
        if (c == '\n' || c == '\r') c = ' ';
    return env;
}

std::string treeVolumeTablesKey(const TreeVolumeInputs& in, const std::string& environment) {
    const forest::TreeModel& m = *in.model;
    const std::vector<TreeElementGpu> elements = treeElements(m);
    const forest::NeedleParams& np = m.cone.params;
    char buf[1024];
    std::snprintf(buf, sizeof buf,
                  "conifer tree volume tables v%d; elements %zu fnv %s; bounds %.9g %.9g %.9g %.9g %.9g %.9g; "
                  "sphere %.9g %.9g %.9g %.9g; rim %.17g; N %d r %.17g l %.17g phi %.17g; cone union fnv %s; "
                  "twig overlap fnv %s; crown overlap fnv %s; shininess %.9g %.9g; directions %d x %d, light %d x %d x %d of %d twigs %d wood, "
                  "grid %d/%d cells; float %zu; ",
                  kTreeVolumeTablesVersion, elements.size(),
                  hashHex(elements.data(), elements.size() * sizeof(TreeElementGpu)).c_str(), m.bounds.min.x,
                  m.bounds.min.y, m.bounds.min.z, m.bounds.max.x, m.bounds.max.y, m.bounds.max.z, m.sphereCentre.x,
                  m.sphereCentre.y, m.sphereCentre.z, m.sphereRadiusWorld, m.cone.rimRadiusWorld, np.needlesPerCone,
                  np.needleRadiusWorld, np.needleLengthWorld, np.needleAngleRad,
                  hashHex(in.coneUnion.data(), sizeof in.coneUnion).c_str(),
                  hashHex(in.twigOverlap.data(), sizeof in.twigOverlap).c_str(),
                  hashHex(in.crownTwigs.data(), sizeof in.crownTwigs).c_str(), double(in.needle.shininess),
                  double(in.bark.shininess), kTreeDirAzimuth, kTreeDirCos, kTreeLightView, kTreeLightLight,
                  kTreeLightAzimuth, kTreeLightTwigs, kTreeLightWood, kTreeVolumeGridCells, kTreeVolumeCells,
                  sizeof(float));
    // The bounds and sphere as exact doubles too (%.9g above is for the reader).
    const double exact[10] = {m.bounds.min.x, m.bounds.min.y, m.bounds.min.z, m.bounds.max.x, m.bounds.max.y,
                              m.bounds.max.z, m.sphereCentre.x, m.sphereCentre.y, m.sphereCentre.z, m.sphereRadiusWorld};
    return buf + ("box fnv " + hashHex(exact, sizeof exact) + "; ") + environment;
}

bool readTreeVolumeTables(const std::filesystem::path& file, const std::string& key, TreeVolumeTables& t) {
    std::ifstream in(file, std::ios::binary);
    if (!in) return false;
    std::string stored;
    if (!std::getline(in, stored) || stored != key) return false;
    Head h{};
    if (!in.read(reinterpret_cast<char*>(&h), sizeof h)) return false;
    for (int a = 0; a < 3; ++a)
        if (h.size[a] < 3 || h.size[a] > kMaxGridAxis) return false;
    if (!(h.cell > 0) || h.elements < 0) return false;
    t.grid.size = glm::ivec3(h.size[0], h.size[1], h.size[2]);
    t.grid.min = glm::vec3(h.min[0], h.min[1], h.min[2]);
    t.grid.max = glm::vec3(h.max[0], h.max[1], h.max[2]);
    t.grid.cellWorld = h.cell;
    t.elements = h.elements;
    t.grid.density.resize(static_cast<std::size_t>(h.size[0]) * h.size[1] * h.size[2]);
    t.directionTable.resize(kDirCells);
    t.opacityTable.resize(kDirCells);
    t.lightTable.resize(kLightCells);
    t.layeredCoverage.resize(kDirCells);
    t.clumping.resize(kDirCells);
    std::uint64_t sum = fnv1a(&h, sizeof h);
    bool ok = true;
    forEachArray(t, [&](void* data, std::size_t bytes) {
        if (!ok) return;
        ok = static_cast<bool>(in.read(static_cast<char*>(data), static_cast<std::streamsize>(bytes)));
        if (ok) sum = fnv1a(data, bytes, sum);
    });
    std::uint64_t storedSum = 0;
    if (!ok || !in.read(reinterpret_cast<char*>(&storedSum), sizeof storedSum) || storedSum != sum) return false;
    in.peek();
    return in.eof(); // exactly the expected size
}

void writeTreeVolumeTables(const std::filesystem::path& file, const std::string& key, const TreeVolumeTables& t) {
    Head h{};
    for (int a = 0; a < 3; ++a) {
        h.size[a] = t.grid.size[a];
        h.min[a] = t.grid.min[a];
        h.max[a] = t.grid.max[a];
    }
    h.cell = t.grid.cellWorld;
    h.elements = t.elements;
    writeFileAtomically(file, [&](std::ostream& out) {
        out << key << '\n';
        out.write(reinterpret_cast<const char*>(&h), sizeof h);
        std::uint64_t sum = fnv1a(&h, sizeof h);
        forEachArray(const_cast<TreeVolumeTables&>(t), [&](void* data, std::size_t bytes) {
            out.write(static_cast<const char*>(data), static_cast<std::streamsize>(bytes));
            sum = fnv1a(data, bytes, sum);
        });
        out.write(reinterpret_cast<const char*>(&sum), sizeof sum);
    });
}

std::filesystem::path TreeVolumeTableCache::file(const std::string& key) const {
    return dir_.empty() ? std::filesystem::path() : dir_ / ("tree-volume-" + scene::fnv1aHex(key) + ".bin");
}

std::vector<const TreeVolumeTables*> TreeVolumeTableCache::get(const gl::ShaderLibrary& shaders,
                                                               const std::vector<TreeVolumeInputs>& inputs) {
    const auto start = std::chrono::steady_clock::now();
    std::vector<const TreeVolumeTables*> out(inputs.size(), nullptr);
    if (inputs.empty()) return out;
    const std::string environment = treeVolumeTablesEnvironment(shaders);
    std::vector<std::string> keys(inputs.size());
    std::vector<std::size_t> missing;
    for (std::size_t i = 0; i < inputs.size(); ++i) {
        keys[i] = treeVolumeTablesKey(inputs[i], environment);
        if (auto it = memory_.find(keys[i]); it != memory_.end()) {
            ++memoryHits_;
            out[i] = &it->second;
            continue;
        }
        TreeVolumeTables t;
        const std::filesystem::path f = file(keys[i]);
        const auto readStart = std::chrono::steady_clock::now();
        if (!f.empty() && readTreeVolumeTables(f, keys[i], t)) {
            ++diskHits_;
            t.madeMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - readStart).count();
            out[i] = &memory_.emplace(keys[i], std::move(t)).first->second;
        } else {
            missing.push_back(i);
        }
    }
    if (!missing.empty()) {
        const TreeVolumeTablePrograms programs(shaders);
        for (std::size_t i : missing) {
            // Two prototypes of one key in this call: the second shares the first's.
            if (auto it = memory_.find(keys[i]); it != memory_.end()) {
                ++memoryHits_;
                out[i] = &it->second;
                continue;
            }
            TreeVolumeTables t = computeTreeVolumeTables(programs, inputs[i]);
            ++computed_;
            if (const std::filesystem::path f = file(keys[i]); !f.empty()) writeTreeVolumeTables(f, keys[i], t);
            out[i] = &memory_.emplace(keys[i], std::move(t)).first->second;
        }
    }
    ms_ += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    return out;
}

} // namespace conifer::render
