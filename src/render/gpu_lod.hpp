#pragma once
// GPU-driven level frames: from "which trees, at which level" to the draw commands without
// per-tree work on the CPU (glsl/lod/gpu_lod.glsl has the frame's steps and the buffers'
// layouts). Built once per LodPass: per instance its world bounding sphere and prototype
// (resident, beside the vertex stages' TreeInstanceGpu), per frame per prototype its limits
// (render::resolveLodLimits: per-prototype CPU work), then three compute steps,
//   lod/cull_trees.comp   frustum, level and fade, order bucket, sprites or resolved cones;
//   lod/sort_draws.comp   a radix sort of the draws by (group, distance, id): deterministic
//                         (render::DrawKeySort);
//   lod/build_draws.comp  the draw records and the indirect commands, per group in order;
// and LodPass::drawGpu issues one glMultiDraw*IndirectCount per program and kind for every
// prototype at once (LodPass's merged buffers, lod/lod_prototype.glsl; glMultiDraw*Indirect
// over the whole section, its unused commands cleared, where GL_ARB_indirect_parameters is
// absent), and one draw for level 4's volumes of every prototype (TreeVolumePass's atlases). The counters the compute steps write (trees per
// level, draws per group) come back through a ring of kCounterFrames buffers, kCounterFrames
// - 1 frames late, unless setWaitForCounts(true) (a single `conifer render` frame, tests).
#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "gl/objects.hpp"
#include "gl/shader_library.hpp"
#include "render/draw_key_sort.hpp"
#include "render/lod.hpp"
#include "render/render_target.hpp"
#include "world/world.hpp"

namespace conifer::render {

// The defines of the level programs' vertex stages (glsl/lod/lod_items.glsl): whether the
// draw record comes from gl_BaseInstanceARB, and the proxies' reach (kProxyReachPixels).
std::map<std::string, std::string> lodItemDefines();
// Whether the driver has what the GPU-driven frames need (compute, multi-draw indirect are
// core in 4.5; GL_ARB_shader_draw_parameters for the records), and a sentence saying why not.
bool gpuLodSupported(std::string* whyNot = nullptr);

// glsl/lod/lod_items.glsl: the draw records, and each prototype's cluster spheres.
constexpr unsigned kLodDrawRecordBinding = 21; // not 9: lib/sky_occlusion.glsl's boxes
constexpr unsigned kClusterSphereBinding = 10;
// glsl/lod/lod_prototype.glsl: each instance's prototype (resident), the prototypes' constants.
constexpr unsigned kTreePrototypeBinding = 19;
constexpr unsigned kLodPrototypeShadingBinding = 22;

// The programs of glsl/lod/gpu_lod.glsl, in drawing order.
enum class LodProgramKind : int { Volume = 0, Twigs = 1, Sprites = 2, Resolved = 3, Needles = 4 };
constexpr int kLodPrograms = 5;

// One draw record (glsl/lod/lod_items.glsl).
struct LodDrawRecord {
    std::uint32_t instance = 0;
    float fade = 1;
    float woodFade = 1;
    std::int32_t clusterMaskOffset = -1;
};
static_assert(sizeof(LodDrawRecord) == 16, "LodDrawRecord must match glsl/lod/lod_items.glsl");

// glsl/lod/gpu_lod.glsl LodPrototypeGpu.
struct LodPrototypeGpu {
    glm::dvec4 limits{0.0};       // lim1, lim2, lim3 (scale 1), lod scale
    glm::vec4 sphere{0.0f};       // tree space
    glm::vec4 cone{0.0f};         // x rim radius
    glm::uvec4 limitsGiven{0u};   // xyz given by the scene
    glm::uvec4 items{0u};         // needles, wood, cones, twigs
    glm::uvec4 orderFirst{0u};    // their first order entry in LodPass's merged buffers
    glm::uvec4 pad{0u};           // std430: the dvec4 makes the array stride a multiple of 32
};
static_assert(sizeof(LodPrototypeGpu) == 128, "LodPrototypeGpu must match glsl/lod/gpu_lod.glsl");

// Item counts of one prototype's kinds, and where their orders start (LodPass's merged buffers).
struct LodPrototypeItems {
    std::uint32_t needles = 0, wood = 0, cones = 0, twigs = 0;
    glm::uvec4 orderFirst{0u}; // needles, wood, cones, twigs
};

// The inputs of one frame's choice.
// Level 4's trees front to back in slices (render/lod_pass.hpp, the tree layer): slice k holds
// the kTreeLayerFirstSlice 2^k trees after the first kTreeLayerFirstSlice (2^k - 1), the last
// all the rest (64 ... 131 008 before it: 12 slices cover 10^5 trees in the geometric series).
constexpr int kTreeLayerSlices = 12;
constexpr int kTreeLayerFirstSlice = 64;

struct GpuLodFrame {
    GLuint instances = 0; // the resident TreeInstanceGpu of every World instance (LodPass)
    GLuint prototypes = 0; // the resident prototype of every World instance (LodPass)
    Frustum frustum;
    int forcedLevel = 0; // 1-4, or 0 for auto
    const scene::LodSettings* lod = nullptr; // the limits given and the fade band
    double lodScale = 1;
    float pixelAngle = 0;
    bool clusterCulling = true;
    // Level 4 into the tree layer (render/lod_pass.hpp): its records front to back and
    // kTreeLayerSlices commands (the slices); false: one command, back to front.
    bool volumesFrontToBack = false;
    TreeLayerTarget layer; // the frame's tree layer where volumesFrontToBack (LodPass::drawGpu)
    // Level 4's trees of one pixel splatted (glsl/lod/tree_splat.glsl), left out of the volume
    // draw; LodPass::drawGpu sets it (render::TreeVolumePass::beginSplats).
    bool splatSubPixel = false;
};

// What the compute steps counted in one frame.
struct GpuLodCounts {
    bool valid = false;            // false until the first counters have come back
    std::uint64_t frame = 0;       // the frame they belong to (frames counted from 1)
    std::array<std::uint32_t, 5> treesPerLevel{};
    std::uint32_t fading = 0, culled = 0, crossing = 0;
    std::uint32_t splats = 0; // level-4 draws splatted (counted in groupDraws' volumes too)
    std::vector<std::uint32_t> groupDraws; // [program * prototypes + prototype] (stats)
    std::vector<std::uint32_t> woodDraws;  // per prototype
};

class GpuLod {
public:
    static constexpr int kCounterFrames = 3;

    GpuLod(const gl::ShaderLibrary& shaders, const world::World& world, const std::vector<LodPrototypeItems>& items,
           bool wholeTrees);
    // The compute steps of one frame; the frame uniforms must be bound (the eye, the pixel angle).
    void run(const GpuLodFrame& frame);
    // After the frame's draws are issued: the counters of this frame (setWaitForCounts(true):
    // waits for the GPU) or of kCounterFrames - 1 frames ago (done by then: no wait).
    void collectCounts();
    void setWaitForCounts(bool wait) { waitForCounts_ = wait; }
    // The latest counters back (this frame's with setWaitForCounts(true)).
    const GpuLodCounts& counts() const { return counts_; }
    // Tests: the last frame's draws in drawing order (reads the keys back: waits, allocates).
    struct Draw {
        std::uint32_t instance = 0, prototype = 0;
        LodProgramKind program = LodProgramKind::Needles;
        float fade = 1, woodFade = 1;
        bool wood = false;
    };
    std::vector<Draw> readDraws() const;

    // The buffers LodPass::drawGpu draws from.
    GLuint records() const { return records_.id(); }
    GLuint elementCommands() const { return elementCommands_.id(); }
    GLuint arrayCommands() const { return arrayCommands_.id(); }
    GLuint volumeCommands() const { return volumeCommands_.id(); }
    GLuint counters() const { return counters_.id(); }
    // Level 4's proxy fit (lod/tree_proxy.comp) over the frame's level-4 records, [0, counters[0]):
    // its indirect dispatch arguments, written by the sort's prepare step; and the most records
    // it can cover (a tree has at most one level-4 draw, and level 4's are the first group).
    GLuint dispatchArguments() const;
    GLintptr proxyDispatchOffset() const;
    std::size_t volumeSlots() const { return world_.instances.size(); }
    bool indirectCount() const { return indirectCount_; }
    // Byte offsets: the element commands of section s (0-3 wood of programs 1-4, 4 twigs,
    // 5 resolved cones, 6 needles), every prototype's; the count of the group of `program`
    // (every prototype's draws) in counters(). Level 2's sprites are at offset 0 of
    // arrayCommands(), level 4's one command at offset 0 of volumeCommands() (or, front to
    // to back, kTreeLayerSlices of them, slice k at byte 20 k).
    GLintptr elementOffset(int section) const;
    GLintptr countOffset(LodProgramKind program) const;
    // The most commands a group can hold: every instance.
    GLsizei capacity() const { return static_cast<GLsizei>(world_.instances.size()); }

    // GPU memory: resident per instance (the spheres and prototypes here, not the
    // TreeInstanceGpu), per-frame working buffers (keys, records, commands, counters), per
    // prototype.
    std::int64_t residentBytes() const { return residentBytes_; }
    std::int64_t frameBytes() const { return frameBytes_; }
    std::int64_t prototypeBytes() const { return prototypeBytes_; }
    std::uint32_t keyCount() const { return keyCount_; }
    int sortPasses() const; // the sort's dispatches per frame

private:
    void readCounters(int ring);

    const world::World& world_;
    gl::Program cull_, build_;
    std::unique_ptr<DrawKeySort> sort_;
    GLint cullFrustum_ = -1, cullForced_ = -1, cullFadeBand_ = -1, cullWholeTrees_ = -1, cullReach_ = -1,
          cullResolved_ = -1, cullBuckets_ = -1, cullSplat_ = -1;
    GLint buildCulling_ = -1, buildVolumeSlices_ = -1;
    gl::Buffer spheres_, prototypes_, keys_, drawInfo_, counters_, records_;
    gl::Buffer elementCommands_, arrayCommands_, volumeCommands_;
    int groupBits_ = 2;
    std::array<gl::Buffer, kCounterFrames> counterRing_;
    std::vector<LodPrototypeGpu> prototypeData_;
    std::vector<std::uint32_t> counterData_; // reserved: read back without allocating
    bool wholeTrees_ = false;
    bool indirectCount_ = false;
    bool waitForCounts_ = false;
    std::uint32_t keyCount_ = 0, counterWords_ = 0;
    std::uint64_t frame_ = 0;
    std::int64_t residentBytes_ = 0, frameBytes_ = 0, prototypeBytes_ = 0;
    GpuLodCounts counts_;
};

} // namespace conifer::render
