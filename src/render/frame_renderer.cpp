#include "render/frame_renderer.hpp"

#include "render/frame_uniforms.hpp"
#include "render/terrain_pass.hpp"
#include "render/tree_pass.hpp"

#include <chrono>
#include <glm/gtc/matrix_inverse.hpp>

namespace conifer::render {

CameraView sceneCamera(const scene::Scene& scene) {
    return {scene.camera.eye, scene.camera.target, static_cast<float>(scene.camera.fovDegrees),
            static_cast<float>(scene.camera.nearWorld), static_cast<float>(scene.camera.farWorld)};
}

FrameRenderer::FrameRenderer(const gl::ShaderLibrary& shaders, const scene::Scene& scene)
    : FrameRenderer(shaders, scene, world::buildWorld(scene)) {}

FrameRenderer::FrameRenderer(const gl::ShaderLibrary& shaders, const scene::Scene& scene, world::World world)
    : scene_(scene), world_(std::move(world)), frameUniforms_(gl::Buffer::create()),
      skyProgram_(shaders.program({"fullscreen.vert", "sky.frag"})),
      emptyVao_(gl::VertexArray::create()),
      terrainPass_(std::make_unique<TerrainPass>(shaders, world_.terrain)),
      treePass_(std::make_unique<TreePass>(shaders, world_)),
      timerStart_(gl::TimestampQuery::create()), timerEnd_(gl::TimestampQuery::create()) {
    glNamedBufferStorage(frameUniforms_.id(), sizeof(FrameUniforms), nullptr, GL_DYNAMIC_STORAGE_BIT);
    stats_.terrainTriangles = terrainPass_->triangleCount();
    const TreePassStats& t = treePass_->stats();
    stats_.geometryBytes = terrainPass_->geometryBytes() + static_cast<std::size_t>(t.geometryBytes);
    stats_.treeGeometryBytes = static_cast<std::size_t>(t.geometryBytes);
    stats_.instanceBytes = static_cast<std::size_t>(t.instanceBytes);
    stats_.trees = world_.instances.size();
    stats_.needlesDrawn = static_cast<std::size_t>(t.needlesDrawn);
    stats_.segmentsDrawn = static_cast<std::size_t>(t.segmentsDrawn);
    stats_.treeTriangles = static_cast<std::size_t>(t.trianglesDrawn);
    stats_.treeDrawCalls = static_cast<std::size_t>(t.drawCalls);
}

FrameRenderer::~FrameRenderer() = default;

void FrameRenderer::render(const CameraView& camera, RenderTarget& target, glm::vec2 jitter) {
    const auto start = std::chrono::steady_clock::now();
    if (target.width() == 0 || target.height() == 0) return; // minimised: nothing to draw
    const CameraMatrices m = cameraMatrices(camera, target.width(), target.height(), jitter);

    FrameUniforms u{};
    u.viewProjection = m.viewProjection;
    u.inverseViewProjection = glm::inverse(m.viewProjection);
    u.eyeWorld = glm::vec4(camera.eye, 1);
    const auto& lights = scene_.lights;
    const int suns = static_cast<int>(std::min<size_t>(lights.suns.size(), kMaxSuns));
    for (int i = 0; i < suns; ++i) {
        u.sunDirToLight[i] = glm::vec4(lights.suns[i].dirToLight, 0);
        u.sunRadiance[i] = glm::vec4(lights.suns[i].color * lights.suns[i].intensity, 0);
    }
    u.skyAmbient = glm::vec4(lights.skyColor * lights.skyIntensity, 0);
    u.skyZenith = glm::vec4(lights.skyZenith, 1);
    u.skyHorizon = glm::vec4(lights.skyHorizon, 1);
    u.viewport = {static_cast<float>(target.width()), static_cast<float>(target.height()), m.pixelAngle, m.tanHalfFov};
    u.counts = {suns, 0, 0, 0};
    glNamedBufferSubData(frameUniforms_.id(), 0, sizeof u, &u);
    glBindBufferBase(GL_UNIFORM_BUFFER, kFrameUniformBinding, frameUniforms_.id());

    // GPU time from timestamps around the frame (GL_TIMESTAMP; llvmpipe's
    // GL_TIME_ELAPSED reads garbage here).
    glQueryCounter(timerStart_.id(), GL_TIMESTAMP);
    target.bindForDrawing();
    glDisable(GL_BLEND);
    glDisable(GL_CULL_FACE);
    glDepthMask(GL_TRUE);
    glClearDepth(1.0);
    glClear(GL_DEPTH_BUFFER_BIT);
    stats_.drawCalls = 0;

    // Sky first, without depth: every pixel gets a background with alpha 1.
    glDisable(GL_DEPTH_TEST);
    glUseProgram(skyProgram_.id());
    glBindVertexArray(emptyVao_.id());
    glDrawArrays(GL_TRIANGLES, 0, 3);
    ++stats_.drawCalls;

    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    terrainPass_->draw();
    ++stats_.drawCalls;

    // Trees after the terrain, same depth test; needles are closed cylinders, so no culling
    // is needed (and none is on: thin geometry of either winding must show).
    treePass_->draw();
    stats_.drawCalls += stats_.treeDrawCalls;

    glQueryCounter(timerEnd_.id(), GL_TIMESTAMP);
    GLuint64 t0 = 0, t1 = 0;
    glGetQueryObjectui64v(timerStart_.id(), GL_QUERY_RESULT, &t0);
    glGetQueryObjectui64v(timerEnd_.id(), GL_QUERY_RESULT, &t1);
    stats_.gpuMs = t1 >= t0 ? static_cast<double>(t1 - t0) * 1e-6 : -1.0;
    stats_.cpuMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

} // namespace conifer::render
