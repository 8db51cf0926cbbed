#pragma once
// Level 4, the whole tree (seed §4.1.3, I_arbre; glsl/lib/tree.glsl says what it integrates
// and what it approximates). Built once per prototype at start-up from level 3:
//   1. the elements level 3 draws (twigs, wood segments: treeElements);
//   2. glsl/lod/tree_coverage.comp: per direction cell, Σ C(V) and the sky term of twigs and
//      of wood; per element its mean coverage C̄ over the sphere;
//   3. on the CPU, treeVolumeGrid: each C̄ spread along its element's axis into a density
//      grid (area per volume, trilinear splats; kTreeVolumeGridCells along the largest extent,
//      one empty cell of padding each side), so ∫ ρ dV = Σ C̄;
//   4. glsl/lod/tree_light.comp: the light per covered area table over (V, L);
//   5. glsl/lod/tree_opacity.comp: the crown's integrated coverage per direction, for trees
//      of a few pixels.
// Drawn by glsl/lod/tree_volume.*: one square of whole pixels per tree, ray marched.
#include <array>
#include <cstdint>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include "forest/tree.hpp"
#include "gl/objects.hpp"
#include "gl/shader_library.hpp"
#include "render/lod.hpp"
#include "scene/scene.hpp"

namespace conifer::render {

// One element of level 3 (glsl/lod/tree_elements.glsl): a twig or a wood segment.
struct TreeElementGpu {
    glm::vec4 baseLength; // xyz base (tree space), w axis length (n dh for a twig)
    glm::vec4 axisKind;   // xyz unit axis, w 0 twig, 1 wood
    glm::vec4 params;     // twig: cone count n, cone spacing dh; wood: mean radius
};
static_assert(sizeof(TreeElementGpu) == 48, "TreeElementGpu must match glsl/lod/tree_elements.glsl");

// The twigs (those with cones) then the wood segments of a tree.
std::vector<TreeElementGpu> treeElements(const forest::TreeModel& tree);

// Direction tables (glsl/lib/tree.glsl treeDirectionCoord): equal solid-angle cells.
constexpr int kTreeDirAzimuth = 32;
constexpr int kTreeDirCos = 16;
// Light table nodes (treeLightCoord): cos θ_V, cos θ_L, azimuth between them.
constexpr int kTreeLightView = 12, kTreeLightLight = 12, kTreeLightAzimuth = 9;
// How many twigs and wood segments (evenly spread over the prototype's lists) the light
// table averages over; each is turned 8 times about the trunk (tree_light.comp).
constexpr int kTreeLightTwigs = 24, kTreeLightWood = 8;

// The crown's density grid (CPU, no GL): (ρ_twig, ρ_wood) per cell, x fastest.
struct TreeVolumeGrid {
    glm::vec3 min{0.0f}, max{0.0f};
    float cellWorld = 0;
    glm::ivec3 size{0};
    std::vector<glm::vec2> density; // area per volume, tree units
    // ∫ ρ dV of each channel: Σ of the splatted coverages.
    glm::dvec2 integral() const;
};

// Spreads element i's coverage meanCoverage[i] along its axis (samples at most half a cell
// apart, trilinear weights) into the grid over `tree`'s bounds.
TreeVolumeGrid treeVolumeGrid(const forest::TreeModel& tree, const std::vector<TreeElementGpu>& elements,
                              const std::vector<float>& meanCoverage);

// One prototype's level-4 tables on the GPU.
struct TreeVolumePrototype {
    gl::Texture3D density, light;
    gl::Texture2D directions, opacity;
    TreeVolumeGrid grid;           // density kept for tests and stats
    std::vector<glm::vec4> directionTable; // (G_twig, sky_twig, G_wood, sky_wood)
    std::vector<glm::vec4> opacityTable;   // (A(V), twig share)
    glm::vec4 sphere{0.0f};        // tree space centre, radius
    scene::Material needle, bark;
    std::int64_t bytes = 0;
};

// The inputs level 3 uses for one prototype (render/lod_pass.cpp computes them).
struct TreeVolumeInputs {
    const forest::TreeModel* model = nullptr;
    scene::Material needle, bark;
    std::array<float, kConeUnionEntries> coneUnion{};
    TwigOverlapTable twigOverlap{};
};

class TreeVolumePass {
public:
    TreeVolumePass(const gl::ShaderLibrary& shaders, const std::vector<TreeVolumeInputs>& prototypes);
    // Draws trees [firstSlot, firstSlot + count) of the bound tree slots (kTreeInstanceBinding),
    // all of prototype `prototype`, at cross-fade weight `fade`: blending, depth state and the
    // strip index buffer's VAO set by the caller (render/lod_pass.cpp).
    void draw(std::size_t prototype, int firstSlot, int count, float fade);
    const TreeVolumePrototype& prototype(std::size_t i) const { return prototypes_[i]; }
    std::int64_t bytes() const;

private:
    gl::Program program_;
    GLint firstTree_ = -1, fade_ = -1, gridMin_ = -1, gridMax_ = -1, gridCell_ = -1, sphere_ = -1, needleDiffuse_ = -1,
          needleSpecular_ = -1, barkDiffuse_ = -1, barkSpecular_ = -1;
    std::size_t current_ = SIZE_MAX; // the prototype whose uniforms the program holds
    std::vector<TreeVolumePrototype> prototypes_;
};

} // namespace conifer::render
