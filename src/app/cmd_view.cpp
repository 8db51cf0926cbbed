// `conifer view`: a window onto the same renderer and framebuffers as `render`; the window
// only presents. Without a display it says so and exits 3, pointing to `render`.
#include "app/cli_util.hpp"
#include "gl/shader_library.hpp"
#include "platform/window.hpp"
#include "render/frame_renderer.hpp"
#include "scene/scene.hpp"

#include <GLFW/glfw3.h>
#include <chrono>
#include <cmath>
#include <glm/geometric.hpp>
#include <iostream>

namespace conifer::app {

namespace {
struct ViewOptions {
    std::string scene;
    std::string vsync = "on";
    int frames = 0; // 0: until closed
};

int runView(const ViewOptions& o) {
    if (const std::string why = platform::whyNoDisplay(); !why.empty()) {
        throw GlUnavailable(why + ". `conifer view` needs a display; render headless instead, e.g. "
                                  "`conifer render " + (o.scene.empty() ? std::string("SCENE") : o.scene) + " -o out.png`");
    }
    scene::Scene scene = o.scene.empty() ? scene::loadDefaultScene() : scene::loadScene(o.scene);
    platform::Window window(scene.image.width, scene.image.height, "conifer — " + scene.file, o.vsync == "on");
    gl::ShaderLibrary shaders{gl::defaultGlslRoot()};
    render::FrameRenderer renderer(shaders, scene);
    const gl::Program present = shaders.program({"fullscreen.vert", "present.frag"});
    const gl::VertexArray emptyVao = gl::VertexArray::create();
    render::RenderTarget target(1, 1);
    render::CameraView camera = render::sceneCamera(scene);
    glm::vec3 forward = glm::normalize(camera.target - camera.eye);
    float yaw = std::atan2(forward.x, -forward.z), pitch = std::asin(forward.y);
    float speed = 20.0f;
    glm::dvec2 lastCursor = window.input().cursor;
    auto last = std::chrono::steady_clock::now();
    for (int frame = 0; !window.shouldClose() && (o.frames == 0 || frame < o.frames); ++frame) {
        window.pollEvents();
        const glm::ivec2 size = window.framebufferSize();
        if (size.x == 0 || size.y == 0) { // minimised: no GL work, no busy loop
            window.waitEvents(0.1);
            continue;
        }
        const auto now = std::chrono::steady_clock::now();
        const float dt = std::min(std::chrono::duration<float>(now - last).count(), 0.25f);
        last = now;
        const auto& in = window.input();
        for (int key : window.takePressedKeys()) {
            if (key == GLFW_KEY_ESCAPE) window.requestClose();
            if (key == GLFW_KEY_HOME) {
                camera = render::sceneCamera(scene);
                forward = glm::normalize(camera.target - camera.eye);
                yaw = std::atan2(forward.x, -forward.z);
                pitch = std::asin(forward.y);
            }
        }
        speed *= std::pow(1.25f, static_cast<float>(window.takeScroll()));
        if (in.mouseRight) {
            const glm::dvec2 d = in.cursor - lastCursor;
            yaw += 0.003f * static_cast<float>(d.x);
            pitch = std::clamp(pitch - 0.003f * static_cast<float>(d.y), -1.55f, 1.55f);
        }
        lastCursor = in.cursor;
        forward = {std::sin(yaw) * std::cos(pitch), std::sin(pitch), -std::cos(yaw) * std::cos(pitch)};
        const glm::vec3 right = glm::normalize(glm::cross(forward, glm::vec3(0, 1, 0)));
        glm::vec3 move(0);
        if (in.keys[GLFW_KEY_W]) move += forward;
        if (in.keys[GLFW_KEY_S]) move -= forward;
        if (in.keys[GLFW_KEY_D]) move += right;
        if (in.keys[GLFW_KEY_A]) move -= right;
        if (in.keys[GLFW_KEY_E] || in.keys[GLFW_KEY_SPACE]) move.y += 1;
        if (in.keys[GLFW_KEY_Q] || in.keys[GLFW_KEY_LEFT_CONTROL]) move.y -= 1;
        const float boost = in.keys[GLFW_KEY_LEFT_SHIFT] ? 4.0f : 1.0f;
        if (glm::length(move) > 0) camera.eye += glm::normalize(move) * speed * boost * dt;
        const float ground = renderer.terrain().height(camera.eye.x, camera.eye.z) + 1.5f;
        camera.eye.y = std::max(camera.eye.y, ground);
        camera.target = camera.eye + forward;

        target.resize(size.x, size.y);
        renderer.render(camera, target);
        glBindFramebuffer(GL_FRAMEBUFFER, 0);
        glViewport(0, 0, size.x, size.y);
        glDisable(GL_DEPTH_TEST);
        glUseProgram(present.id());
        glBindTextureUnit(0, target.colorTexture());
        glBindVertexArray(emptyVao.id());
        glDrawArrays(GL_TRIANGLES, 0, 3);
        window.swapBuffers();
    }
    for (const std::string& e : window.takeErrors()) std::cerr << "conifer: warning: " << e << "\n";
    return 0;
}
} // namespace

void addViewCommand(CLI::App& app, Action& action) {
    auto o = std::make_shared<ViewOptions>();
    CLI::App* cmd = app.add_subcommand("view", "Fly through a scene in a window (needs a display)");
    cmd->add_option("scene", o->scene, "Scene file (JSON); default: assets/scenes/default.json");
    cmd->add_option("--vsync", o->vsync, "Synchronise with the display: on or off (off for measurements)")
        ->check(CLI::IsMember({"on", "off"}))->capture_default_str();
    cmd->add_option("--frames", o->frames, "Quit after this many frames (0: run until closed)");
    cmd->callback([&action, o] { action = [o] { return runView(*o); }; });
}

} // namespace conifer::app
