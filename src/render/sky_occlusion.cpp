#include "render/sky_occlusion.hpp"

#include "core/atomic_file.hpp"

#include "render/lod_tree.hpp"
#include "render/tree_volume_cache.hpp" // kTreeVolumeTablesVersion
#include "scene/scene.hpp" // fnv1aHex

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>

#include <glm/common.hpp>
#include <unistd.h>

namespace conifer::render {

namespace {

std::size_t cellCount() { return static_cast<std::size_t>(kSkyGridCells.x) * kSkyGridCells.y * kSkyGridCells.z; }

// The file's payload after the key line: box min, box max (3 floats each), the two means,
// then the cells.
bool readGrid(const std::filesystem::path& file, const std::string& key, SkyVisibilityGrid& g) {
    std::ifstream in(file, std::ios::binary);
    if (!in) return false;
    std::string stored;
    if (!std::getline(in, stored) || stored != key) return false;
    float head[8];
    in.read(reinterpret_cast<char*>(head), sizeof head);
    g.visibility.resize(cellCount());
    in.read(reinterpret_cast<char*>(g.visibility.data()), static_cast<std::streamsize>(g.visibility.size() * sizeof(float)));
    if (!in) return false;
    in.peek();
    if (!in.eof()) return false; // exactly the expected size
    g.boxMin = {head[0], head[1], head[2]};
    g.boxMax = {head[3], head[4], head[5]};
    g.meanTwig = head[6];
    g.meanWood = head[7];
    g.size = kSkyGridCells;
    return true;
}

void writeGrid(const std::filesystem::path& file, const std::string& key, const SkyVisibilityGrid& g) {
    writeFileAtomically(file, [&](std::ostream& out) {
        const float head[8] = {g.boxMin.x, g.boxMin.y, g.boxMin.z, g.boxMax.x, g.boxMax.y, g.boxMax.z, g.meanTwig, g.meanWood};
        out << key << '\n';
        out.write(reinterpret_cast<const char*>(head), sizeof head);
        out.write(reinterpret_cast<const char*>(g.visibility.data()), static_cast<std::streamsize>(g.visibility.size() * sizeof(float)));
    });
}

// S at the cell centres of the density grid, weighted by each channel's density: the mean
// sky visibility of the prototype's twigs and of its wood (level 4's trees below a few pixels).
void densityWeightedMeans(SkyVisibilityGrid& g, const TreeVolumeGrid& density) {
    double sum[2] = {0, 0}, weight[2] = {0, 0};
    for (int z = 0; z < density.size.z; ++z)
        for (int y = 0; y < density.size.y; ++y)
            for (int x = 0; x < density.size.x; ++x) {
                const glm::vec2 rho = density.density[(static_cast<std::size_t>(z) * density.size.y + y) * density.size.x + x];
                const glm::vec3 p = density.min + (glm::vec3(x, y, z) + 0.5f) * density.cellWorld;
                const double s = g.at(p);
                for (int c = 0; c < 2; ++c) {
                    sum[c] += rho[c] * s;
                    weight[c] += rho[c];
                }
            }
    g.meanTwig = weight[0] > 0 ? static_cast<float>(sum[0] / weight[0]) : 1.0f;
    g.meanWood = weight[1] > 0 ? static_cast<float>(sum[1] / weight[1]) : 1.0f;
}

} // namespace

float SkyVisibilityGrid::at(glm::vec3 p) const {
    const glm::vec3 u = glm::clamp((p - boxMin) / (boxMax - boxMin) * glm::vec3(size) - 0.5f, glm::vec3(0.0f),
                                   glm::vec3(size - 1));
    const glm::ivec3 i0 = glm::min(glm::ivec3(glm::floor(u)), size - 1);
    const glm::vec3 f = u - glm::vec3(i0);
    float s = 0;
    for (int corner = 0; corner < 8; ++corner) {
        const glm::ivec3 o(corner & 1, (corner >> 1) & 1, corner >> 2);
        const glm::ivec3 j = glm::min(i0 + o, size - 1);
        const float w = (o.x ? f.x : 1 - f.x) * (o.y ? f.y : 1 - f.y) * (o.z ? f.z : 1 - f.z);
        s += w * visibility[(static_cast<std::size_t>(j.z) * size.y + j.y) * size.x + j.x];
    }
    return s;
}

std::string skyVisibilityKey(const forest::TreeModel& tree) {
    // The level-4 medium depends on the level-3 elements (twigs, wood), the tree's bounds
    // (the density grid's box) and the needle tables (the twigs' coverage).
    const std::vector<TreeElementGpu> elements = treeElements(tree);
    std::string bytes(reinterpret_cast<const char*>(elements.data()), elements.size() * sizeof(TreeElementGpu));
    const double bounds[6] = {tree.bounds.min.x, tree.bounds.min.y, tree.bounds.min.z,
                              tree.bounds.max.x, tree.bounds.max.y, tree.bounds.max.z};
    bytes.append(reinterpret_cast<const char*>(bounds), sizeof bounds);
    char buf[256];
    // The level-4 tables' version too: the medium's direction factors carry the clumping index.
    std::snprintf(buf, sizeof buf, "conifer sky visibility v%d; cells %d %d %d; strata %d x %d; level 4 grid %d/%d tables v%d; elements %zu fnv %s; ",
                  kSkyVisibilityVersion, kSkyGridCells.x, kSkyGridCells.y, kSkyGridCells.z, kSkyRings, kSkyAzimuths,
                  kTreeVolumeGridCells, kTreeVolumeCells, kTreeVolumeTablesVersion, elements.size(), scene::fnv1aHex(bytes).c_str());
    return buf + needleTablesKey(tree.cone.params);
}

SkyOcclusion::SkyOcclusion(const gl::ShaderLibrary& shaders, const world::World& world, NeedleTableCache& tables,
                           const std::filesystem::path& cacheDir) {
    const auto start = std::chrono::steady_clock::now();
    const std::size_t n = world.prototypes.size();
    grids_.resize(n);
    std::vector<std::string> keys(n);
    std::vector<std::filesystem::path> files(n);
    std::vector<std::size_t> missing;
    for (std::size_t i = 0; i < n; ++i) {
        keys[i] = skyVisibilityKey(world.prototypes[i].model);
        if (!cacheDir.empty()) files[i] = cacheDir / ("sky-visibility-" + scene::fnv1aHex(keys[i]) + ".bin");
        if (!files[i].empty() && readGrid(files[i], keys[i], grids_[i])) ++diskHits_;
        else missing.push_back(i);
    }
    if (!missing.empty()) {
        // The missing prototypes' level-4 media (their whole tables: the direction factors
        // need the clumping calibration), then S on the GPU.
        std::vector<TreeVolumeInputs> inputs;
        for (std::size_t i : missing) {
            const world::Prototype& p = world.prototypes[i];
            const NeedleTables& t = tables.get(p.model.cone.params);
            // Level 3's crown overlap, as LodPass gives it to level 4 (the same tables).
            const CrownOverlapLevel crown = p.model.twigs.empty()
                                                ? onesCrownOverlap()
                                                : tables.crownOverlap({&p.model, t.coneUnion, t.twigOverlap}).twigs;
            inputs.push_back({&p.model, p.needle, p.bark, t.coneUnion, t.twigOverlap, crown});
        }
        const TreeVolumePass volumes(shaders, inputs, {}, &tables.treeVolumes());
        const gl::Program program =
            shaders.program({"lod/sky_visibility.comp"},
                            {{"SKY_RINGS", std::to_string(kSkyRings)}, {"SKY_AZIMUTHS", std::to_string(kSkyAzimuths)}});
        const GLuint id = program.id();
        const GLsizei cells = static_cast<GLsizei>(cellCount());
        for (std::size_t k = 0; k < missing.size(); ++k) {
            const TreeVolumePrototype& v = volumes.prototype(k);
            SkyVisibilityGrid& g = grids_[missing[k]];
            g.boxMin = v.grid.min;
            g.boxMax = v.grid.max;
            g.size = kSkyGridCells;
            gl::Buffer out = gl::Buffer::create();
            glNamedBufferStorage(out.id(), static_cast<GLsizeiptr>(cells * sizeof(float)), nullptr, 0);
            glProgramUniform3iv(id, glGetUniformLocation(id, "uSize"), 1, &kSkyGridCells.x);
            glProgramUniform3fv(id, glGetUniformLocation(id, "uBoxMin"), 1, &g.boxMin.x);
            glProgramUniform3fv(id, glGetUniformLocation(id, "uBoxMax"), 1, &g.boxMax.x);
            glProgramUniform3fv(id, glGetUniformLocation(id, "uGridMin"), 1, &v.grid.min.x);
            glProgramUniform3fv(id, glGetUniformLocation(id, "uGridMax"), 1, &v.grid.max.x);
            glProgramUniform1f(id, glGetUniformLocation(id, "uGridCell"), v.grid.cellWorld);
            glUseProgram(id);
            glBindTextureUnit(0, v.density.id());
            glBindTextureUnit(1, v.directions.id());
            glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 3, out.id());
            glDispatchCompute(static_cast<GLuint>((cells + 31) / 32), 1, 1);
            glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
            g.visibility.resize(cellCount());
            glGetNamedBufferSubData(out.id(), 0, static_cast<GLsizeiptr>(cells * sizeof(float)), g.visibility.data());
            densityWeightedMeans(g, v.grid);
            ++computed_;
            if (!files[missing[k]].empty()) writeGrid(files[missing[k]], keys[missing[k]], g);
        }
        glBindTextureUnit(0, 0);
        glBindTextureUnit(1, 0);
        glUseProgram(0);
    }

    // The atlas: prototype k in slices [k nz, (k + 1) nz).
    const glm::ivec3 c = kSkyGridCells;
    atlas_ = gl::Texture3D::create();
    glTextureStorage3D(atlas_.id(), 1, GL_R32F, c.x, c.y, c.z * static_cast<GLsizei>(std::max<std::size_t>(n, 1)));
    std::vector<SkyVisibilityBoxGpu> boxes;
    for (std::size_t i = 0; i < n; ++i) {
        const SkyVisibilityGrid& g = grids_[i];
        glTextureSubImage3D(atlas_.id(), 0, 0, 0, static_cast<GLint>(i) * c.z, c.x, c.y, c.z, GL_RED, GL_FLOAT,
                            g.visibility.data());
        boxes.push_back({glm::vec4(g.boxMin, g.meanTwig), glm::vec4(g.boxMax, g.meanWood)});
    }
    if (boxes.empty()) boxes.push_back({glm::vec4(0, 0, 0, 1), glm::vec4(1, 1, 1, 1)});
    glTextureParameteri(atlas_.id(), GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    glTextureParameteri(atlas_.id(), GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    for (GLenum wrap : {GL_TEXTURE_WRAP_S, GL_TEXTURE_WRAP_T, GL_TEXTURE_WRAP_R})
        glTextureParameteri(atlas_.id(), wrap, GL_CLAMP_TO_EDGE);
    std::int64_t scratch = 0;
    boxes_ = gl::staticBuffer(boxes, scratch);
    buildMs_ = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

void SkyOcclusion::bind() const {
    glBindTextureUnit(kSkyVisibilityUnit, atlas_.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, kSkyBoxesBinding, boxes_.id());
}

std::int64_t SkyOcclusion::bytes() const {
    return static_cast<std::int64_t>(grids_.size() * (cellCount() * sizeof(float) + sizeof(SkyVisibilityBoxGpu)));
}

} // namespace conifer::render
