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
//      of a few pixels;
//   6. the clumping index Ω(V) (as canopy models call it): the density grid's Beer–Lambert
//      covers less than level 3's layers where twigs bunch (a whorl, a branch: −12…−16 %
//      at two cells per pixel on both pines), so G(V) is scaled per direction until the
//      marched coverage equals level 3's own composite at lim3 (level3LayeredCoverage); A(V)
//      is then that composite (tests/lod/test_lod_tree checks it against the marched proxy).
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
#include "render/crown_overlap.hpp"
#include "render/lod.hpp"
#include "render/pass_variant.hpp"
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
// 16 x 9 cells: 32 x 16 took 27 s of start-up for the Norway spruce's 21 826 elements
// (coverage 4.7 s, level 3's layered composite 22 s). An odd count of cos cells puts one on
// the horizon, where level 3's coverage dips (whorls edge-on: the complex pine 198 m^2 at
// cos 0, 212 / 222 at cos -/+0.125); 8 cells, centred at +-0.125, interpolated over the dip
// (level 4 +5.9 % against level 3 there, docs/lod.md).
constexpr int kTreeDirAzimuth = 16;
constexpr int kTreeDirCos = 9;
// Rays per side of the opacity pass's square (glsl/lod/tree_opacity.comp) over the grid's
// bounding disc: 40 aliased the horizontal whorls of paper_5_2_204's pine seen edge-on (its
// integrated coverage 14 % under its march at the horizon, 9 % at 5°).
constexpr int kTreeOpacityRays = 64;
// Light table nodes (treeLightCoord): cos θ_V, cos θ_L, azimuth between them.
constexpr int kTreeLightView = 10, kTreeLightLight = 10, kTreeLightAzimuth = 8;
// How many twigs and wood segments (evenly spread over the prototype's lists) the light
// table averages over; each is turned TREE_TURNS = 4 times about the trunk (tree_light.comp).
// (24 twigs, 8 turns, 12 x 12 x 9 nodes took 1.9 s at start-up on llvmpipe; 12 twigs, 6 turns
// left the Scots pine seen from above +5.3 % off level 3's light per covered area.)
constexpr int kTreeLightTwigs = 24, kTreeLightWood = 6;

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

// Which blocks of `grid` (blockCells cells on a side, x fastest) hold density, for the
// fragments' march to skip the rest (glsl/lib/tree.glsl treeOccupiedSpan): 1 where any cell
// a trilinear lookup inside the block reads (the block's cells and one more on each side,
// clamped to the grid) is non-zero, else 0. Conservative: the density is exactly zero in a
// block marked 0.
struct TreeOccupancy {
    glm::ivec3 size{0};
    int blockCells = 0;
    std::vector<std::uint8_t> occupied;
};
constexpr int kTreeOccupancyBlock = 4;
TreeOccupancy treeOccupancy(const TreeVolumeGrid& grid, int blockCells = kTreeOccupancyBlock);

// The footprint march's density mips (lib/tree.glsl treeFootprintLevel; docs/lod.md "The
// march matched to the pixel footprint"): the density atlas holds kTreeDensityMips levels,
// level l the grids pre-filtered over blocks of 2^l cells (treeDensityHalved, l times). Each grid starts on a multiple of 2^(kTreeDensityMips − 1) cells, so no coarse texel
// averages two grids, with kTreeDensityMipGap empty cells around it: at level l the grid's
// density reaches 1.5 · 2^l cells beyond its box, where the march goes (its box widened by
// that), and a lookup there reads texels whose near side is at most 2 · 2^l cells beyond the
// box: never the next grid's, nor the atlas' clamped edge (must match TREE_DENSITY_MIPS in
// glsl/lib/tree.glsl). The view with mip filtering is on unit kTreeDensityMipUnit
// (lod/tree_volume.glsl uDensityMips; units 8-15 are the shadows').
constexpr int kTreeDensityMips = 4;
constexpr int kTreeDensityMipGap = 2 << (kTreeDensityMips - 1);
constexpr int kTreeDensityMipUnit = 16;
// One mip step of an (RG) density volume of `size` texels of `cellWorld` (tree units), x
// fastest, every axis even: each 2x2x2 block one cell whose transmittance along each axis is
// the mean of its 4 columns' (the mean of their coverage, which is what a pixel over them
// sees), averaged over the 3 axes, its channels in the block's proportions. Thin blocks keep
// their mean; clumped ones get less than it (a mean density would cover more, by the concavity
// of 1 − e^(−τ): +11.6 % tree signal on §5.2's lone trees).
std::vector<glm::vec2> treeDensityHalved(const std::vector<glm::vec2>& density, glm::ivec3 size, double cellWorld);

// A convex hull of the crown's density for level 4's proxy (glsl/lod/tree_volume.vert): rings
// about the trunk's axis (tree space x = z = 0) at kTreeCrownRings heights from the lowest to
// the highest point where a trilinear lookup reads density, each ring the circumscribed
// kTreeCrownRingPoints-gon of radius `radius` (the same in the shader). Between two rings the
// frustum they span holds every point of density between their heights: a ring's radius is the
// largest of the slabs on either side. So a pixel whose ray meets density lies inside the
// hull's projection (the proxy's quad is fitted around it).
constexpr int kTreeCrownRings = 6, kTreeCrownRingPoints = 8;
struct TreeCrownHull {
    std::array<glm::vec2, kTreeCrownRings> rings{}; // (height, circumscribed radius), tree units
    bool empty = true;
};
TreeCrownHull treeCrownHull(const TreeVolumeGrid& grid);

// Level 3's coverage of the whole tree (area, tree units^2) seen along each direction cell
// of the direction tables, composited as level 3 draws it (glsl/lod/strip.vert, twig_strip.frag,
// needle_strip.frag): an unresolved twig a strip a pixel wide with ends dilated by half a
// pixel, its coverage C_i(V) (coverage[k * elements + i], glsl/lod/tree_coverage.comp) spread
// evenly; a resolved twig (R at least half a pixel) a strip of its width 2R, not dilated,
// with the medium's chord profile across; the wood a strip of its width plus a pixel without
// caps, each sample covered by the fraction of the pixel's width the branch covers; blended as
// independent layers (1 − Π(1 − c)), at pixel footprint pixelWorld, orthographic,
// samplesPerPixel^2 samples per pixel. With crownTwigs, each unresolved twig strip's alpha is
// scaled by the crown overlap table as glsl/lod/strip.vert scales it.
std::vector<double> level3LayeredCoverage(const forest::TreeModel& tree, const std::vector<TreeElementGpu>& elements,
                                          const std::vector<float>& coverage, double pixelWorld, int samplesPerPixel,
                                          const CrownOverlapLevel* crownTwigs = nullptr);

// The inputs level 3 uses for one prototype (render/lod_pass.cpp computes them).
struct TreeVolumeInputs {
    const forest::TreeModel* model = nullptr;
    scene::Material needle, bark;
    std::array<float, kConeUnionEntries> coneUnion{};
    TwigOverlapTable twigOverlap{};
    // Level 3's crown overlap scales (render/crown_overlap.hpp): Ω is calibrated on level 3
    // as it draws its twigs (all ones: unscaled).
    CrownOverlapLevel crownTwigs = onesCrownOverlap();
};

// One prototype's level-4 tables on the CPU, as steps 2-6 leave them: what the disk cache
// (render/tree_volume_cache.hpp) stores and what TreeVolumePass uploads.
struct TreeVolumeTables {
    TreeVolumeGrid grid;
    std::vector<glm::vec4> directionTable; // (Ω G_twig, sky_twig, Ω G_wood, sky_wood), dirCells
    std::vector<glm::vec4> opacityTable;   // (A(V), twig share), dirCells
    std::vector<glm::vec4> lightTable;     // kTreeLightView x kTreeLightLight x kTreeLightAzimuth
    std::vector<double> layeredCoverage;   // level 3's own composite per direction (step 6)
    std::vector<float> clumping;           // Ω(V) per direction cell
    int elements = 0;                      // twigs and wood segments integrated
    double madeMs = 0; // time to compute them, or to read them from the disk (not stored)
};

// The three compute programs of steps 2, 4 and 5.
struct TreeVolumeTablePrograms {
    explicit TreeVolumeTablePrograms(const gl::ShaderLibrary& shaders);
    gl::Program coverage, light, opacity;
};

// Steps 1-6 for one prototype on the GPU (and the CPU for 3 and 6); the GL state it binds
// (programs, SSBO bindings 2-4, texture units 0-1) is left unbound.
TreeVolumeTables computeTreeVolumeTables(const TreeVolumeTablePrograms& programs, const TreeVolumeInputs& in);

class TreeVolumeTableCache;

// One prototype's level-4 tables on the GPU.
struct TreeVolumePrototype {
    gl::Texture3D density, light;
    gl::Texture3D occupancy;       // treeOccupancy of the grid, for the fragments' march (R8)
    int occupancyBlock = kTreeOccupancyBlock;
    gl::Texture2D directions, opacity;
    TreeVolumeGrid grid;           // density kept for tests and stats
    std::vector<glm::vec4> directionTable; // (G_twig, sky_twig, G_wood, sky_wood)
    std::vector<glm::vec4> opacityTable;   // (A(V), twig share)
    std::vector<double> layeredCoverage;   // level 3's own composite per direction (step 6)
    std::vector<float> clumping;           // Ω(V) per direction cell
    glm::vec4 sphere{0.0f};        // tree space centre, radius
    TreeCrownHull crownHull;       // the proxy's hull (treeCrownHull of the grid)
    scene::Material needle, bark;
    std::int64_t bytes = 0;
    // Start-up time of these tables: made (computed or read, maybe for an earlier pass of this
    // process) and uploaded (CONIFER_LOD4_TIMING=1 prints the steps of a computation).
    double buildMs = 0;
};

// One prototype's level-4 constants and its place in TreeVolumePass's atlases
// (glsl/lod/tree_volume.glsl TreeVolumeRecord, std430).
struct TreeVolumeRecordGpu {
    glm::vec4 gridMin{0.0f};  // xyz the grid's box, w its cell
    glm::vec4 gridMax{0.0f};
    glm::vec4 atlasMin{0.0f}; // the box whose [0, 1]^3 is the whole density atlas
    glm::vec4 atlasMax{0.0f};
    glm::vec4 sphere{0.0f};
    glm::vec4 needleDiffuse{0.0f}, needleSpecular{0.0f}, barkDiffuse{0.0f}, barkSpecular{0.0f};
    glm::ivec4 occupancy{0};  // xyz its first block in the occupancy atlas, w cells per block
    glm::ivec4 blocks{0};     // xyz its blocks, w its layer of the direction tables
    glm::vec4 light{0.0f};    // x its first row in the light atlas, y the atlas' rows, z its own
    std::array<glm::vec4, kTreeCrownRings / 2> crownRings{}; // the hull's rings 2i (xy), 2i + 1 (zw)
};
static_assert(sizeof(TreeVolumeRecordGpu) == 240 && kTreeCrownRings % 2 == 0, "TreeVolumeRecordGpu must match glsl/lod/tree_volume.glsl");
// glsl/lod/tree_volume.glsl: the records, and each instance's prototype (LodPass's, bound by the caller).
constexpr unsigned kTreeVolumeRecordBinding = 23;
// glsl/lod/tree_proxy.glsl: the proxies (one TreeProxyGpu per draw record slot) and their count.
constexpr unsigned kTreeProxyBinding = 25;
constexpr unsigned kTreeProxyCountBinding = 26;
constexpr GLsizeiptr kTreeProxyBytes = 48; // TreeProxyGpu
// glsl/lod/tree_splat.glsl: the sub-pixel trees' accumulation buffer (TREE_SPLAT_WORDS words a
// pixel), its box of pixels written, and the frame's depth the splats are tested against.
constexpr unsigned kTreeSplatBinding = 27;
constexpr unsigned kTreeSplatBoxBinding = 28;
constexpr unsigned kTreeSplatDepthUnit = 17;
constexpr int kTreeSplatWords = 5;

class TreeVolumePass {
public:
    // variant: shadows and atmosphere of the eye's view, or the sun's view (render/pass_variant.hpp).
    // cache: where the tables come from (memory, disk, else computed and kept there), shared by
    // the eye's view, the sun's and the sky grids; null: computed here, kept nowhere.
    TreeVolumePass(const gl::ShaderLibrary& shaders, const std::vector<TreeVolumeInputs>& prototypes,
                   const PassVariant& variant = {}, TreeVolumeTableCache* cache = nullptr);
    // Draws trees [firstSlot, firstSlot + count) of the bound tree slots (kTreeInstanceBinding),
    // of any prototypes (each tree's own, through the instances' prototypes at binding 19,
    // render/gpu_lod.hpp kTreePrototypeBinding): blending, depth state and the strip index
    // buffer's VAO set by the caller (render/lod_pass.cpp). The trees' draw records
    // (glsl/lod/lod_items.glsl) from firstSlot on hold their weights.
    // Their proxies are fitted here first (lod/tree_proxy.comp), so the frame uniforms and the
    // records must be bound.
    void draw(int firstSlot, int count);
    // draw() in two steps, so that the splatted trees can be laid over the frame between them.
    void fitProxies(int firstSlot, int count);
    void drawFitted(int firstSlot, int count);
    // Level 4's trees of one pixel (glsl/lod/tree_splat.glsl; docs/lod.md "The splat of the
    // sub-pixel trees"): from here to endSplats(), the proxy fits of both paths add them to a
    // buffer of width x height pixels (the viewport the proxies are fitted in) where their depth
    // is above `depthTexture`'s (the frame's so far, reversed Z), instead of drawing them.
    // The buffer grows only (a steady frame allocates nothing).
    void beginSplats(int width, int height, GLuint depthTexture);
    void endSplats();
    bool splatting() const { return splatting_; }
    // The splatted trees over the bound framebuffer (lod/tree_splat.*: the box of pixels
    // written), premultiplied over, or `under` what it holds (a tree layer composited front to
    // back); it zeroes the buffer for the next frame. Leaves blending on with that function
    // and the depth test as it found it.
    void compositeSplats(bool under = false);
    // The GPU-driven frames (render/gpu_lod.hpp): the one command at byte `commandOffset` of
    // the bound GL_DRAW_INDIRECT_BUFFER (the level-4 trees of every prototype, back to front),
    // after fitProxiesIndirect.
    void drawIndirect(GLintptr commandOffset);
    // The GPU-driven frames: the proxies of records [0, n), n the uint at byte 0 of `countBuffer`,
    // in the dispatch whose arguments are at `dispatchOffset` of `dispatchBuffer` (GpuLod).
    // `slots`: the records' capacity.
    void fitProxiesIndirect(GLuint countBuffer, GLuint dispatchBuffer, GLintptr dispatchOffset, std::size_t slots);
    const TreeVolumePrototype& prototype(std::size_t i) const { return prototypes_[i]; }
    // Its program (render::LodPass sets the tree layer's uniforms of lod/tree_volume.frag).
    GLuint program() const { return program_.id(); }
    // GPU memory: the prototypes' own textures (kept for the sky grids, render/sky_occlusion)
    // and the atlases and records the draws read.
    std::int64_t bytes() const;
    std::int64_t atlasBytes() const { return atlasBytes_; }

private:
    void bindTables();
    void reserveProxies(std::size_t slots);
    void buildAtlases(const std::vector<TreeOccupancy>& occupancies, const std::vector<const std::vector<glm::vec4>*>& lights);
    gl::Program program_;
    GLint lodDraw_ = -1; // uLodDraw, without GL_ARB_shader_draw_parameters
    gl::Program proxyProgram_; // lod/tree_proxy.comp
    GLint proxyFirst_ = -1;
    gl::Buffer proxies_, proxyCount_; // per draw record slot; the CPU path's count
    GLint proxySplat_ = -1, proxySplatSize_ = -1;
    gl::Program splatProgram_;         // lod/tree_splat.vert, .frag (not in the sun's view)
    GLint splatSize_ = -1;
    gl::Buffer splats_, splatBox_;     // kTreeSplatWords per pixel; the box written
    std::size_t splatPixels_ = 0;      // the buffer's capacity
    int splatWidth_ = 0, splatHeight_ = 0;
    GLuint splatDepth_ = 0;
    bool splatting_ = false;
    std::size_t proxySlots_ = 0;
    std::vector<TreeVolumePrototype> prototypes_;
    gl::Texture3D densityAtlas_, lightAtlas_, occupancyAtlas_;
    gl::Texture3D densityMips_; // a view of densityAtlas_'s levels, mip-filtered
    gl::Texture2DArray directionAtlas_, opacityAtlas_;
    gl::Buffer records_;
    std::int64_t atlasBytes_ = 0;
};

} // namespace conifer::render
