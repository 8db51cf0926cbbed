#pragma once
// Sky occlusion (issue #15, "Sky light"; glsl/lib/sky_occlusion.glsl says what it computes):
// per prototype, a grid of the sky's cosine-weighted visibility S(x) through the crown's own
// level-4 medium (render/lod_tree.hpp: level 3's coverage per volume, its direction factors),
// built once at start-up by glsl/lod/sky_visibility.comp and sampled at the fragment's
// tree-space position by every level (0-4). All prototypes' grids are one 3D texture,
// kSkyGridCells each, stacked along z, with each prototype's tree-space box (and its mean S
// over twigs and wood, for level 4's tiny trees) in an SSBO indexed by the prototype.
//
// Cached on disk beside the needle tables (render/table_cache.hpp, the same folder): one file
// per prototype, <dir>/sky-visibility-<fnv1a-64 of the key>.bin, the key on its first line
// (version, grid and integration sizes, the needle tables' key, the fnv1a of the prototype's
// level-3 elements and bounds), then the box, the means and the grid. On a hit nothing of level
// 4 is built here; on a miss the prototype's level-4 tables are taken from the shared cache
// (NeedleTableCache::treeVolumes(): computed once per process, kept on disk) and the file
// written. A change to level 4's medium or to sky_visibility.comp must bump
// kSkyVisibilityVersion.
#include <cstdint>
#include <filesystem>
#include <vector>

#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include "gl/objects.hpp"
#include "gl/shader_library.hpp"
#include "render/table_cache.hpp"
#include "world/world.hpp"

namespace conifer::render {

constexpr int kSkyVisibilityVersion = 1;
constexpr glm::ivec3 kSkyGridCells{32, 32, 32}; // per prototype (x, y, z), over the level-4 box
constexpr int kSkyRings = 8, kSkyAzimuths = 16;  // sky_visibility.comp's cosine-weighted strata
constexpr unsigned kSkyBoxesBinding = 9;         // glsl/lib/sky_occlusion.glsl, SSBO
constexpr unsigned kSkyVisibilityUnit = 4;       // glsl/lib/sky_occlusion.glsl, sampler3D

// One prototype's entry of the SSBO (glsl/lib/sky_occlusion.glsl SkyVisibilityBox).
struct SkyVisibilityBoxGpu {
    glm::vec4 boxMin; // xyz tree space, w mean S over the twigs' coverage
    glm::vec4 boxMax; // xyz tree space, w mean S over the wood's
};
static_assert(sizeof(SkyVisibilityBoxGpu) == 32, "SkyVisibilityBoxGpu must match glsl/lib/sky_occlusion.glsl");

// One prototype's grid on the CPU (tests, stats): S at the cell centres, x fastest.
struct SkyVisibilityGrid {
    glm::vec3 boxMin{0.0f}, boxMax{0.0f};
    glm::ivec3 size = kSkyGridCells;
    std::vector<float> visibility;
    float meanTwig = 1, meanWood = 1; // S weighted by level 4's twig and wood density
    // Trilinear between cell centres, clamped to the outer ones (as the shader samples it).
    float at(glm::vec3 pTree) const;
};

class SkyOcclusion {
public:
    // Builds (or reads from `cacheDir`, empty: no disk cache) every prototype's grid; the
    // needle tables come from `tables` (level 4 needs them on a miss).
    SkyOcclusion(const gl::ShaderLibrary& shaders, const world::World& world, NeedleTableCache& tables,
                 const std::filesystem::path& cacheDir);
    // The atlas at texture unit kSkyVisibilityUnit, the boxes at SSBO kSkyBoxesBinding.
    void bind() const;
    const SkyVisibilityGrid& grid(std::size_t prototype) const { return grids_[prototype]; }
    std::size_t prototypes() const { return grids_.size(); }
    int computed() const { return computed_; }
    int diskHits() const { return diskHits_; }
    double buildMs() const { return buildMs_; }
    std::int64_t bytes() const;

private:
    std::vector<SkyVisibilityGrid> grids_;
    gl::Texture3D atlas_;
    gl::Buffer boxes_;
    int computed_ = 0, diskHits_ = 0;
    double buildMs_ = 0;
};

// The cache key of one prototype's grid (no GL).
std::string skyVisibilityKey(const forest::TreeModel& tree);

} // namespace conifer::render
