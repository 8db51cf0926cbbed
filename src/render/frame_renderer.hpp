#pragma once
// Renders one frame of a scene into a RenderTarget: sky, terrain, then the trees (level 0:
// wood and explicit needles, render/tree_pass.hpp). Built once per scene (geometry,
// programs, instances); per frame only the uniform buffer changes.
#include "gl/objects.hpp"
#include "gl/shader_library.hpp"
#include "render/camera.hpp"
#include "render/render_target.hpp"
#include "scene/scene.hpp"
#include "terrain/fractal_terrain.hpp"
#include "world/world.hpp"

#include <memory>

namespace conifer::render {

class TerrainPass;
class TreePass;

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
    const terrain::FractalTerrain& terrain() const { return world_.terrain; }
    const world::World& world() const { return world_; }

private:
    const scene::Scene& scene_;
    world::World world_;
    gl::Buffer frameUniforms_;
    gl::Program skyProgram_;
    gl::VertexArray emptyVao_;
    std::unique_ptr<TerrainPass> terrainPass_;
    std::unique_ptr<TreePass> treePass_;
    gl::TimestampQuery timerStart_, timerEnd_;
    FrameStats stats_;
};

// Camera of the scene file.
CameraView sceneCamera(const scene::Scene& scene);

} // namespace conifer::render
