#pragma once
// Renders one frame of a scene into a RenderTarget: sky, terrain, then the trees. Built
// once per scene (geometry, programs); per frame only the uniform buffer changes.
#include "gl/objects.hpp"
#include "gl/shader_library.hpp"
#include "render/camera.hpp"
#include "render/render_target.hpp"
#include "scene/scene.hpp"
#include "terrain/fractal_terrain.hpp"

#include <memory>

namespace conifer::render {

class TerrainPass;

struct FrameStats {
    std::size_t terrainTriangles = 0;
    std::size_t drawCalls = 0;
    std::size_t geometryBytes = 0;
    double cpuMs = 0;
    double gpuMs = -1; // -1 when timer queries are unavailable
};

class FrameRenderer {
public:
    FrameRenderer(const gl::ShaderLibrary& shaders, const scene::Scene& scene);
    ~FrameRenderer();

    // One frame; `jitterPixels` shifts the image plane for supersampling.
    void render(const CameraView& camera, RenderTarget& target, glm::vec2 jitterPixels = {0, 0});
    const FrameStats& stats() const { return stats_; }
    const terrain::FractalTerrain& terrain() const { return terrain_; }

private:
    const scene::Scene& scene_;
    terrain::FractalTerrain terrain_;
    gl::Buffer frameUniforms_;
    gl::Program skyProgram_;
    gl::VertexArray emptyVao_;
    std::unique_ptr<TerrainPass> terrainPass_;
    gl::TimestampQuery timerStart_, timerEnd_;
    FrameStats stats_;
};

// Camera of the scene file.
CameraView sceneCamera(const scene::Scene& scene);

} // namespace conifer::render
