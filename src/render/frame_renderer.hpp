#pragma once
// Renders one frame of a scene into a RenderTarget: sky, terrain, then the trees, either all
// at level 0 (wood and explicit needles, render/tree_pass.hpp) or each at the level of
// detail its distance asks for (render/lod.hpp, render/lod_pass.hpp): frustum-culled, sorted
// back to front, cross-faded over the fade band. Built once per scene (geometry, programs,
// instances); per frame only the uniform buffer and the small per-tree slot buffer change.
#include "gl/objects.hpp"
#include "gl/shader_library.hpp"
#include "render/camera.hpp"
#include "render/lod_pass.hpp"
#include "render/render_target.hpp"
#include "scene/scene.hpp"
#include "terrain/fractal_terrain.hpp"
#include "world/world.hpp"

#include <memory>

namespace conifer::render {

class TerrainPass;
class TreePass;
class LodPass;
class ShadowPass;
class SkyOcclusion;

struct FrameStats {
    std::size_t terrainTriangles = 0;
    std::size_t drawCalls = 0;
    std::size_t geometryBytes = 0;  // terrain + tree prototype buffers + unit meshes
    std::size_t treeGeometryBytes = 0; // tree prototype buffers (segments, needles) + unit meshes
    std::size_t instanceBytes = 0;  // tree instance buffer
    std::size_t trees = 0;          // tree instances drawn
    std::size_t needlesDrawn = 0;   // explicit needles (level 0)
    std::size_t segmentsDrawn = 0;  // trunk and branch segments
    std::size_t treeTriangles = 0;  // triangles of all tree draws
    std::size_t treeDrawCalls = 0;
    double cpuMs = 0;
    double gpuMs = -1; // -1 when timer queries are unavailable
    // Fragment shader invocations of the frame (GL_ARB_pipeline_statistics_query); -1 when
    // the driver cannot count them.
    long long fragmentsShaded = -1;
    // Level of detail (per frame; level 0 frames: all trees at level 0, none culled).
    int level = 0;                   // the forced level, or -1 for auto
    std::size_t treesPerLevel[5] = {0, 0, 0, 0, 0}; // a fading tree counts at its nearer level
    std::size_t treesFading = 0;     // trees drawn at two levels (cross-fade band)
    std::size_t treesCulled = 0;     // outside the view frustum
    std::size_t proxiesDrawn = 0;    // needle strips + cone points + twig strips + wood strips
    // Twig-cluster culling of the trees crossing the frustum (render/lod_clusters.hpp), per
    // draw (a fading tree counts twice): clusters tested and culled, proxies culled with them.
    std::size_t treesCrossing = 0, clustersTested = 0, clustersCulled = 0, proxiesCulled = 0;
    std::size_t needleStrips = 0, conePoints = 0, twigStrips = 0, woodStrips = 0;
    std::size_t conesResolved = 0; // of conePoints, drawn as resolved cones (render/lod_pass.hpp)
    double lim1World = 0, lim2World = 0; // of the first prototype at scale 1, times lodScale
    double lodScale = 1;                 // the frame budget's factor on the limits (setLodScale)
    double crownResolution = 1;          // level 4's tree layer resolution (setCrownResolution)
    // Sun shadows (render/shadow_pass.hpp): maps re-rendered by this frame (0 while the sun
    // and the levels stay as they were).
    std::size_t shadowMapsRendered = 0;
    double lim3World = 0;                // level 4, as lim1 and lim2
    std::size_t treeVolumes = 0;         // level-4 proxies drawn (one per tree and level-4 draw)
    std::size_t treeSplats = 0;          // of which splatted, not rasterised (GPU path; 0 on the CPU path)
    // Level 4's fragments that marched the crown and those the tree layer culled
    // (render/lod_pass.hpp), this frame's; -1 unless setCountMarches(true).
    long long treeMarches = -1, treeMarchesCulled = -1;
    // GPU-driven frames (render/gpu_lod.hpp): whether this frame's levels were chosen and drawn
    // that way, and how many frames late the per-level counts above are (0: this frame's;
    // on the GPU path the cluster counts and proxiesCulled stay 0: the vertex stage culls).
    bool gpuLod = false;
    int lodCountsLag = 0;
    // CPU time of render() until its last draw call is issued (no wait for the GPU): the
    // submission cost, which on the GPU path does not grow with the number of trees.
    double submitMs = 0;
    // GPU memory of the level frames: resident per instance (TreeInstanceGpu, the GPU path's
    // spheres and prototypes), the GPU path's per-frame working buffers (keys, records,
    // commands), per prototype (its constants, levels 1-4).
    std::size_t lodInstanceBytes = 0, lodFrameBytes = 0, lodPrototypeBytes = 0;
    // The level pass's items, orders and tables (all prototypes), of which level 4's atlases.
    std::size_t lodGeometryBytes = 0, lodVolumeAtlasBytes = 0;
};

class FrameRenderer {
public:
    // Builds the scene's World (terrain, prototypes, forest) itself.
    FrameRenderer(const gl::ShaderLibrary& shaders, const scene::Scene& scene);
    // Draws a World built beforehand (world::buildWorld(scene)).
    FrameRenderer(const gl::ShaderLibrary& shaders, const scene::Scene& scene, world::World world);
    ~FrameRenderer();

    // One frame; `jitterPixels` shifts the image plane for supersampling.
    void render(const CameraView& camera, RenderTarget& target, glm::vec2 jitterPixels = {0, 0});
    const FrameStats& stats() const { return stats_; }
    // Start-up: the level pass's build (tables, GPU buffers; the first time a level > 0 is
    // used), and where its tables came from (render/table_cache.hpp).
    double lodPassBuildMs() const { return lodPassBuildMs_; }
    // The eye's level pass (null before a level > 0 was set): what it built, for tests and stats.
    const LodPass* lodPass() const { return lodPass_.get(); }
    const NeedleTableCache& tableCache() const { return tableCache_; }
    // The prototypes' sky visibility grids (render/sky_occlusion.hpp), null without
    // `lights.sky.occlusion`.
    const SkyOcclusion* skyOcclusion() const { return skyOcclusion_.get(); }
    const terrain::FractalTerrain& terrain() const { return world_.terrain; }
    const world::World& world() const { return world_; }
    // Level of detail: level ("auto", "0".."4"), lim1/lim2/lim3 (0 = default rule), fade band.
    // Initially the scene's limits and fade band at level 0 (the reference, as before the
    // levels existed); setLod(scene.lod) follows the scene. Throws InputError for a bad level.
    void setLod(const scene::LodSettings& lod);
    const scene::LodSettings& lod() const { return lod_; }
    // A frame budget's factor on the auto limits (lim1 and lim2, derived or given), in (0, 1]:
    // below 1 each level is used nearer the eye, so more trees are drawn at coarser levels
    // (viewer::FrameBudget). 1 is full quality; a screenshot sets 1 for its capture.
    void setLodScale(double scale);
    double lodScale() const { return lodScale_; }
    // Level 4's crowns drawn into a tree layer at this fraction of the frame's resolution per
    // axis, in [scene::kMinCrownResolution, 1] (docs/lod.md "The tree layer at reduced
    // resolution"); setLod() sets the scene's lod.crown_resolution, a frame budget lowers it
    // (viewer::FrameBudget), a screenshot sets 1. Throws InputError outside that range.
    void setCrownResolution(double fraction);
    double crownResolution() const { return crownResolution_; }
    static void checkCrownResolution(double fraction, const std::string& key);
    // false: the frames draw no tree, only terrain and sky (the background a tree mask and the
    // tree signal are measured against: the viewer's budget error, tests). True by default.
    void setDrawTrees(bool on) { drawTrees_ = on; }
    // Tests: exact per-item back-to-front order every frame instead of the bucket orders.
    void setExactOrder(bool exact);
    // Tests: draw every twig cluster of the trees crossing the frustum (culling on by default).
    void setClusterCulling(bool on);
    // Which path chooses and draws the levels: Auto, the GPU-driven frames (render/gpu_lod.hpp)
    // where the driver allows (gpuLodSupported), whatever the number of prototypes (each
    // level's trees of every prototype one back-to-front stream, level 4's too), else the CPU
    // path (a draw per tree and kind); Cpu (tests, `--cpu-lod`); Gpu (tests, `--gpu-lod`:
    // the same as Auto where the driver allows). setExactOrder(true) implies the CPU path.
    enum class LodPath { Auto, Cpu, Gpu };
    void setLodPath(LodPath path) { lodPath_ = path; }
    void setCpuLod(bool cpu) { lodPath_ = cpu ? LodPath::Cpu : LodPath::Auto; }
    LodPath lodPath() const { return lodPath_; }
    // Tests and `render --count-marches`: count level 4's marched and culled fragments each
    // frame (FrameStats::treeMarches; an atomic add per fragment, and a wait for the GPU).
    void setCountMarches(bool on);
    // The GPU path's per-level counts: by default this frame's (read back after its draws are
    // issued, waiting for the GPU: `conifer render`, the bench, tests), or with false read back
    // kCounterFrames - 1 frames late without waiting (the viewer's panel).
    void setWaitForLodCounts(bool wait);
    // Tests: the CPU path's draws of the last frame (back to front); the level pass is lodPass().
    const std::vector<LodTreeDraw>& cpuLodDraws() const { return draws_; }

private:
    void ensureLodPass();
    // Rebuilds the passes when the scene's shadows or atmosphere were switched (the viewer):
    // their shader variants differ (render/pass_variant.hpp).
    void ensureVariant();
    void buildPasses();
    bool wholeTreesNeeded() const { return level_ == kLodLevelAuto || level_ == 4; }
    bool needleStripsNeeded() const { return level_ == kLodLevelAuto || level_ == 1; }
    void drawTreesLod(const CameraView& camera, const glm::mat4& viewProjection, float pixelAngle);
    void drawTreesGpu(const glm::mat4& viewProjection, float pixelAngle);
    void copyProxyCounts(const LodPassFrameStats& f);
    void collectGpuStats(); // after the frame's draws were issued (render/gpu_lod.hpp)
    void setLimitStats(float pixelAngle);
    CrownOcclusion layerCrownOcclusion() const;

    const scene::Scene& scene_;
    world::World world_;
    gl::Buffer frameUniforms_, layerUniforms_, environmentUniforms_;
    PassVariant variant_;
    // Before the passes that read it (the shadow pass and the levels keep a reference).
    NeedleTableCache tableCache_{defaultTableCacheDir()};
    std::unique_ptr<ShadowPass> shadowPass_; // scenes with a shadowed sun
    std::unique_ptr<SkyOcclusion> skyOcclusion_; // scenes with lights.sky.occlusion
    gl::Program skyProgram_;
    gl::VertexArray emptyVao_;
    std::unique_ptr<TerrainPass> terrainPass_;
    std::unique_ptr<TreePass> treePass_;
    double lodPassBuildMs_ = 0;
    std::unique_ptr<LodPass> lodPass_; // built on the first frame that needs it
    const gl::ShaderLibrary& shaders_;
    scene::LodSettings lod_;
    int level_ = 0;
    double lodScale_ = 1;
    double crownResolution_ = 1;
    bool drawTrees_ = true;
    bool exactOrder_ = false;
    bool clusterCulling_ = true;
    LodPath lodPath_ = LodPath::Auto;
    bool waitForLodCounts_ = true;
    bool countMarches_ = false;
    TreeLayerTarget treeLayer_; // this frame's target's tree layer (render/lod_pass.hpp)
    struct TreeKey { float distance; std::uint32_t instance; bool crossesFrustum; };
    std::vector<TreeKey> visible_;         // reserved: no per-frame allocation
    std::vector<LodTreeDraw> draws_;
    std::vector<LodLimits> prototypeLimits_; // resolveLodLimits per prototype, this frame's pixel
    gl::TimestampQuery timerStart_, timerEnd_;
    gl::FragmentQuery fragments_;
    FrameStats stats_;
};

// Camera of the scene file.
CameraView sceneCamera(const scene::Scene& scene);

} // namespace conifer::render
