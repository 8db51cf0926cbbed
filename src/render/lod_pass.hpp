#pragma once
// Levels 1-3 of the hierarchy (render/lod.hpp chooses them per tree), drawn tree by tree back
// to front with premultiplied-alpha blending:
//   level 1: every needle a strip facing the eye (glsl/lod/strip.vert + needle_strip.frag);
//   level 2: every needle cone a point sprite over its footprint (glsl/lod/cone_point.*);
//   level 3: every twig a strip over its cylinder (glsl/lod/strip.vert + twig_strip.frag);
//   the trunk and branches at every level: strips; those at least a pixel wide are opaque and
//   drawn first with depth writes, the thinner ones blended with their tree.
// Built once per World: per kind (needles, wood segments, cones, twigs) one SSBO of every
// prototype's items in turn, and for each of kOrderBuckets view directions a back-to-front
// order of each prototype's items (a uint per item, the merged item index); per prototype its
// constants (LodPrototypeShadingGpu, one SSBO, lod/lod_prototype.glsl) and tables (cone
// halves, twig light, cluster spheres: one buffer each, the prototypes' in turn); every
// instance's TreeInstanceGpu and prototype, resident. So a draw of any prototype's trees
// needs no state of its own, and one multi-draw covers every prototype. A draw of a tree at a level reads
// its draw record (render::LodDrawRecord: instance, fade weights, cluster culling) through
// its base instance, and its bucket's order through its first vertex (glsl/lod/lod_items.glsl).
// Two ways to fill them per frame:
//   drawGpu (the default, render/gpu_lod.hpp): compute passes choose, sort and write the
//     records and indirect commands; the CPU issues one multi-draw per level program and
//     kind and one for level 4's volumes, whatever the number of trees and prototypes;
//   draw (the CPU path, kept to check the GPU one and for the sun's view): the records of
//     the given draws (16 bytes per tree and level) and a draw call per tree and kind; the CPU
//     vectors are reserved at construction, so a steady frame allocates nothing.
// Level 4's crowns go back to front over the frame, or (CrownOcclusion Layer, Cull) front to
// back into the frame's tree layer in slices, culled where the crowns in front left the pixel
// opaque, the layer then laid over the frame (drawTreeLayer; docs/lod.md "The tree layer").
// A tree that crosses the frustum is culled twig cluster by twig cluster (render/lod_clusters):
// on the CPU path a mask of its visible clusters goes with its draws, on the GPU path the
// vertex stage tests each item's cluster sphere; either way the vertex stage drops the rest.
#include <array>
#include <cstdint>
#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "gl/objects.hpp"
#include "gl/shader_library.hpp"
#include "render/gpu_lod.hpp"
#include "render/lod.hpp"
#include "render/table_cache.hpp"
#include "render/lod_clusters.hpp"
#include "render/lod_tree.hpp"
#include "render/pass_variant.hpp"
#include "render/render_target.hpp"
#include "render/tree_pass.hpp"
#include "world/world.hpp"

namespace conifer::render {

constexpr unsigned kLodOrderBinding = 3; // glsl/lod/lod_items.glsl
// The cone-half table (glsl/lod/cone_table.glsl): its binding and size.
constexpr unsigned kConeTableBinding = 5;
// glsl/lod/lod_items.glsl: each item's cluster, and the frame's cluster masks.
constexpr unsigned kItemClusterBinding = 6;
constexpr unsigned kClusterMaskBinding = 7;
constexpr int kConeTableCells = 24 * 24 * 16;
// The twig level's light table (glsl/lod/twig_table.glsl, forest::twigLightTable): its binding.
constexpr unsigned kTwigLightTableBinding = 8;

// Level 2 draws a tree's cones as sprites (glsl/lod/cone_point.*) while its nearest cones are
// below this many pixels across, and beyond as resolved cones (glsl/lod/cone_resolved.*, the
// eye ray meets each cone), which a forced level 2 or a small lim1 shows up close.
constexpr float kResolvedConePixels = 3.0f;

// One needle cone (tree space), glsl/lod/cone_point.vert.
struct ConeGpu {
    glm::vec4 apex; // xyz apex on the twig axis, w the twig's cone count n
    glm::vec4 axis; // xyz unit axis, w the twig's cone spacing dh
};
static_assert(sizeof(ConeGpu) == 32, "ConeGpu must match glsl/lod/cone_point.vert");

// One twig (tree space), glsl/lod/strip.vert (ITEM_KIND 2).
struct TwigGpu {
    glm::vec4 baseLength;  // xyz base, w axis length n dh
    glm::vec4 axisSpacing; // xyz unit axis, w cone spacing dh
};
static_assert(sizeof(TwigGpu) == 32, "TwigGpu must match glsl/lod/strip.vert");

// One prototype's constants for the level programs 1-3 (glsl/lod/lod_prototype.glsl).
struct LodPrototypeShadingGpu {
    glm::vec4 needleDiffuse{0.0f};    // xyz kd, w shininess
    glm::vec4 needleSpecular{0.0f};   // xyz ks
    glm::vec4 barkDiffuse{0.0f};      // xyz kd below the bark band, w shininess
    glm::vec4 barkSpecular{0.0f};     // xyz ks
    glm::vec4 barkUpperDiffuse{0.0f}; // xyz kd above the band
    glm::vec4 needles{0.0f};          // N, r, l, phi
    glm::vec4 shape{0.0f};            // xy the bark band (tree space), z twig radius
    glm::uvec4 bases{0u};             // x first cluster sphere, y first cone-table cell, z first twig-light word
    std::array<float, kConeUnionEntries> coneUnion{};
    TwigOverlapTable twigOverlap{};
    StripOverlapTable stripOverlap{};
    CrownOverlapLevel crownCones{}, crownTwigs{}; // render::crownOverlapTable: levels 2 and 3
    std::array<float, 3> pad{};                   // std430: the struct's size a multiple of 16
};
static_assert(sizeof(LodPrototypeShadingGpu) == 9248,
              "LodPrototypeShadingGpu must match glsl/lod/lod_prototype.glsl");
static_assert(kConeUnionEntries == 33 && std::tuple_size_v<TwigOverlapTable> == 357 &&
                  kStripOverlapWidths == 15 && std::tuple_size_v<CrownOverlapLevel> == 936,
              "the table sizes of glsl/lod/lod_prototype.glsl");

std::vector<ConeGpu> needleCones(const forest::TreeModel& tree);
std::vector<TwigGpu> twigCylinders(const forest::TreeModel& tree);

// One tree to draw at one level: instance index into World::instances.
struct LodTreeDraw {
    std::uint32_t instance = 0;
    int level = 1;            // 1, 2, 3 or 4
    float weight = 1;         // cross-fade weight (premultiplied output scaled by it)
    bool drawWood = true;     // the wood once per tree, with the first of its levels (level 4's
                              // volume has its own wood: a level-3 draw fading into level 4
                              // draws its wood at its own weight, woodWeight)
    bool crossesFrustum = false; // its sphere is not wholly inside: cull its twig clusters
    float woodWeight = 1;     // cross-fade weight of the thin (blended) wood
};

// Level 4's crowns (scene::LodSettings::crownOcclusion; docs/lod.md, "The tree layer"):
// Off: back to front straight over the frame; Layer: front to back into the frame's tree layer
// (render::TreeLayerTarget) with the "under" operator, then the layer over the frame (the same
// image up to float rounding); Cull: the layer, and each crown's fragments read what the
// crowns in front left (in slices, glTextureBarrier between them): none marched where the
// pixel is already opaque, the others' march stopped once it is.
enum class CrownOcclusion { Off, Layer, Cull };
// "off", "layer", "cull"; InputError naming `key` otherwise.
CrownOcclusion parseCrownOcclusion(const std::string& mode, const std::string& key);
// Units and bindings of lod/tree_volume.frag and lod/tree_layer.frag.
constexpr unsigned kTreeLayerUnit = 6;
constexpr unsigned kTreeMarchCountBinding = 24;

// Level 4's fragments of the frames counted since LodPass::setCountMarches(true) or the last
// readMarchCounts(): those that marched the crown, and those the layer culled.
struct TreeMarchCounts {
    std::uint64_t marched = 0, culled = 0;
};

struct LodPassFrameStats {
    std::int64_t drawCalls = 0;
    std::int64_t needleStrips = 0;
    std::int64_t conePoints = 0;     // sprites and resolved cones
    std::int64_t conesResolved = 0;  // of which resolved
    std::int64_t twigStrips = 0;
    std::int64_t woodStrips = 0;
    std::int64_t clustersTested = 0; // clusters of trees crossing the frustum, per draw
    std::int64_t clustersCulled = 0;
    std::int64_t proxiesCulled = 0;  // items of culled clusters (not counted as drawn above)
    std::int64_t treeVolumes = 0;    // level-4 proxies (one per tree drawn at level 4, splatted ones included)
    std::int64_t treeSplats = 0;     // of which splatted, not drawn (GPU path; the CPU path does not count them: 0)
};

class LodPass {
public:
    // twigSelfShadowing: scene::LodSettings::twigSelfShadowing (a shader variant of level 3).
    // `tables`: where the prototypes' start-up tables come from (render/table_cache.hpp).
    // variant: shadows, atmosphere, or the sun's view (render/shadow_pass.hpp), where every
    // proxy is blended additively (its optical depth's moments) and nothing writes depth.
    // wholeTrees: build level 4's tables (render/lod_tree.hpp; a frame that draws level 4
    // needs them), a start-up cost the forced levels 1-3 need not pay. Without them a level-4
    // draw is drawn at level 3. The sun's view builds its own (its caster variant of level 4,
    // glsl/lod/tree_volume.frag; render/shadow_pass.cpp).
    // needleStrips: build level 1's needle strips and their 26 back-to-front orders (0.4-1.3 s
    // and 57-121 MB of GPU memory a species prototype), which only a frame that may draw level
    // 1 needs (auto, or forced 1); without them a level-1 draw must not be asked for.
    LodPass(const gl::ShaderLibrary& shaders, const world::World& world, bool twigSelfShadowing,
            NeedleTableCache& tables, const PassVariant& variant = {}, bool wholeTrees = false,
            bool needleStrips = true);
    const PassVariant& variant() const { return variant_; }
    bool twigSelfShadowing() const { return twigSelfShadowing_; }
    // `draws` back to front. Frame uniforms bound by the caller, depth test on; leaves
    // blending off and depth writes on. `eyeWorld` picks each tree's order bucket; the
    // frustum and the pixel angle (rad) cull the twig clusters of trees crossing it.
    // `layer`: the frame's tree layer, used where crownOcclusion() is not Off (null: level 4
    // back to front over the frame, as the sun's view draws it).
    void draw(const std::vector<LodTreeDraw>& draws, glm::vec3 eyeWorld, const Frustum& frustum, float pixelAngle,
              const TreeLayerTarget* layer = nullptr);
    // The GPU-driven frame (render/gpu_lod.hpp): the same state before and after as draw().
    // Needs hasGpuLod(). frameStats() then holds the draw calls of this frame and the
    // proxies of the counters' frame (gpuLod().counts(), late by up to two frames).
    void drawGpu(const GpuLodFrame& frame);
    // After drawGpu and the frame's other draws: its counters (GpuLod::collectCounts) and the
    // proxies drawn in frameStats().
    void collectGpuStats();
    bool hasGpuLod() const { return gpu_ != nullptr; }
    GpuLod& gpuLod() { return *gpu_; }
    const GpuLod& gpuLod() const { return *gpu_; }
    // Resident per instance: the vertex stages' TreeInstanceGpu (bytes).
    std::int64_t instanceBytes() const { return instanceBytes_; }
    // Tests: draw every cluster of every tree (the frame must not change, only its cost).
    void setClusterCulling(bool on) { clusterCulling_ = on; }
    // Tests: sort each tree's items by their exact distance to the eye every frame instead of
    // using the bucket orders (slow, allocates; for measuring the ordering error).
    void setExactOrder(bool exact) { exactOrder_ = exact; }
    const LodPassFrameStats& frameStats() const { return frame_; }
    // Level 4's crowns: back to front, or front to back through the tree layer, culled or not.
    void setCrownOcclusion(CrownOcclusion mode) { crownOcclusion_ = mode; }
    CrownOcclusion crownOcclusion() const { return crownOcclusion_; }
    // Tests and --count-marches: level 4's fragments counted (an atomic add each: slower).
    void setCountMarches(bool on);
    // Level 4's march matched to the pixel footprint (lib/tree.glsl treeVolumeMarchFootprint),
    // where the crowns are drawn into a tree layer of kFootprintMarchResolution of the frame or
    // less; elsewhere, and at full resolution always, the full march (docs/lod.md "The march
    // matched to the pixel footprint": at 1/2 it took §5.2's lone trees' signal −1.2 % further,
    // past the layer's own 2 % bound there).
    void setFootprintMarch(bool on) { footprintMarch_ = on; }
    // Level 4's trees of one pixel splatted instead of drawn (glsl/lod/tree_splat.glsl; docs/lod.md
    // "The splat of the sub-pixel trees"): on both paths, in the frame's pixels where its depth
    // (the bound framebuffer's) is a texture, or in a reduced tree layer's texels; not in the sun's view.
    void setSplatSubPixel(bool on) { splatSubPixel_ = on; }
    bool splatSubPixel() const { return splatSubPixel_; }
    static constexpr double kFootprintMarchResolution = 0.25;
    // The counts since the last call (waits for the GPU), then zeroed.
    TreeMarchCounts readMarchCounts();
    std::int64_t geometryBytes() const { return geometryBytes_; }
    // Level 4's per-prototype tables (render/lod_tree.hpp).
    const TreeVolumePass& treeVolumes() const { return *treeVolumes_; }
    bool hasTreeVolumes() const { return treeVolumes_ != nullptr; }
    bool hasNeedleStrips() const { return needleStrips_; }

private:
    // One kind's items of every prototype: the prototypes' items in turn, the clusters of
    // each (the prototype's cluster index), the orders (kOrderBuckets per prototype).
    struct KindBuffers {
        gl::Buffer items, orders, clusters;
    };
    // One prototype's share of a kind.
    struct Kind {
        GLint first = 0;      // its first item in KindBuffers::items
        GLint orderFirst = 0; // its first order entry: bucket b's order at orderFirst + b count
        GLint count = 0;
        std::vector<std::uint32_t> perCluster; // items in each cluster (stats)
        std::vector<glm::vec3> keyPoints; // tree space, for the exact order
    };
    // A level program and its uniform locations (looked up once); the per-prototype
    // constants are the prototype's record (lod/lod_prototype.glsl), not uniforms.
    struct LodProgram {
        gl::Program program;
        GLint fade = -1, woodPass = -1, lodDraw = -1, frustum = -1;
        LodProgram() = default;
        explicit LodProgram(gl::Program p);
    };
    struct PrototypeGpu {
        Kind needles, wood, cones, twigs;
        std::array<float, kConeUnionEntries> coneUnion{}; // render::coneUnionTable (level 4's inputs)
        TwigOverlapTable twigOverlap{};                   // render::twigOverlapTable
        CrownOverlapTable crownOverlap{};                 // render::crownOverlapTable (levels 2, 3; level 4's inputs)
        TreeClusters clusters;
    };
    // maskOffset: the tree's cluster mask in maskData_, -1 when all of it is inside.
    // mode GL_POINTS: one vertex per item; GL_TRIANGLES: strips, through stripIndices_.
    void drawKind(const LodProgram& program, const KindBuffers& buffers, const Kind& kind, int slot, int bucket,
                  GLenum mode, const forest::TreeInstance& tree, glm::vec3 eye);
    // Binds the item, cluster and order buffers of a kind (both paths).
    void bindKind(const KindBuffers& kind) const;
    // Binds what every level program reads whatever its kind: the instances, their prototypes,
    // the prototypes' constants and tables (both paths).
    void bindShared() const;
    // GPU path: the multi-draw of one group's commands (render/gpu_lod.hpp).
    void multiDraw(const LodProgram& program, GLenum mode, GLintptr commands, LodProgramKind group);
    // Every program's frustum planes (the GPU path's cluster test, lod_items.glsl).
    void setFrustum(const Frustum& frustum);
    // Whether level 2 draws this tree's cones resolved (its nearest cones >= kResolvedConePixels).
    bool coneResolved(const LodTreeDraw& d, float pixelAngle, glm::vec3 eye) const;
    // Level 4's lod/tree_volume.frag uniforms for a draw that culls against the layer or not.
    void setVolumeUniforms(bool layerCull, bool reducedLayer = false);
    // Level 4's trees front to back into `layer` in kTreeLayerSlices slices (render/gpu_lod.hpp),
    // then the layer over the frame: the CPU path's draws [firstSlot, firstSlot + count) (their
    // records front to back), or count < 0, the GPU path's commands in the bound indirect buffer.
    // Blending on, depth writes off and the depth test on before and after. A reduced layer
    // (layer.reduced()) first gets its depth (lod/tree_layer_depth.frag), is drawn with the
    // frame uniforms of its viewport, and is upsampled over the frame along its depth edges
    // (lod/tree_layer_upsample.frag); the frame's uniforms and viewport are bound again after.
    void drawTreeLayer(const TreeLayerTarget& layer, int firstSlot, int count);
    // Starts level 4's splat for this frame where it applies (setSplatSubPixel): true if it did.
    // In the frame's pixels and against its depth (the bound framebuffer's), or in a reduced
    // layer's texels (`reduced`, its proxies fitted there) against the layer's own depth.
    bool beginSplats(const TreeLayerTarget* reduced);
    // A reduced layer's own depth: the farthest frame depth under each texel
    // (lod/tree_layer_depth.frag), with the layer's framebuffer and viewport left bound.
    void compositeSplats(bool under);
    void drawLayerDepth(const TreeLayerTarget& layer);
    // The items `kind` loses to the culled clusters in `mask` (the tree's words from maskOffset).
    std::int64_t culledItems(const Kind& kind, int maskOffset) const;

    const world::World& world_;
    LodProgram needleProgram_, woodProgram_, coneProgram_, coneResolvedProgram_, twigProgram_;
    gl::VertexArray emptyVao_;
    gl::Buffer instances_;              // every World instance's TreeInstanceGpu, resident
    gl::Buffer instancePrototypes_;     // every World instance's prototype, resident
    KindBuffers needles_, wood_, cones_, twigs_; // every prototype's items of each kind
    gl::Buffer shading_;                // LodPrototypeShadingGpu per prototype
    gl::Buffer coneTables_, twigLightTables_, clusterSpheres_; // the prototypes' in turn
    gl::Buffer records_, exactOrder_Buffer_; // the CPU path's draw records
    gl::Buffer stripIndices_;           // 6 per item of the largest kind: (0, 1, 2), (2, 1, 3) + 4i
    gl::Buffer maskBuffer_;             // the frame's cluster masks (grown when a frame needs more)
    std::size_t maskCapacityWords_ = 0;
    std::vector<LodDrawRecord> recordData_;
    std::unique_ptr<GpuLod> gpu_;       // the GPU-driven frames, where the driver has them
    std::int64_t instanceBytes_ = 0;
    std::vector<std::uint32_t> maskData_;
    std::vector<int> maskOffsets_;      // per draw
    std::vector<PrototypeGpu> prototypes_;
    std::unique_ptr<TreeVolumePass> treeVolumes_;
    gl::Program layerComposite_;        // lod/tree_layer.frag (not in the sun's view)
    gl::Program layerDepth_, layerUpsample_; // the reduced layer's depth and composite
    GLint layerDepthFramePerLayer_ = -1, layerUpsampleLayerPerFrame_ = -1;
    GLint volumeLayerCull_ = -1, volumeCountMarches_ = -1, volumeFootprintMarch_ = -1;
    gl::Buffer marchCounts_;            // lod/tree_volume.frag TreeMarchCounts
    CrownOcclusion crownOcclusion_ = CrownOcclusion::Off;
    bool countMarches_ = false;
    bool footprintMarch_ = true;
    bool splatSubPixel_ = true;
    bool layerDepthReady_ = false; // drawGpu drew the reduced layer's depth before the fit
    std::vector<LodTreeDraw> layerOrder_; // the CPU path's draws, level 4 first front to back (reserved)
    bool needleStrips_ = true; // level 1's needle strips were built (the constructor's flag)
    std::int64_t geometryBytes_ = 0;
    bool exactOrder_ = false;
    bool clusterCulling_ = true;
    bool twigSelfShadowing_ = false;
    PassVariant variant_;
    LodPassFrameStats frame_;
};

} // namespace conifer::render
