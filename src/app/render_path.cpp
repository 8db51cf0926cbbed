#include "app/render_path.hpp"

#include "core/error.hpp"
#include "gl/shader_library.hpp"
#include "render/offscreen.hpp"
#include "viewer/camera_path.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

namespace conifer::app {

namespace {
std::string formatVec3(glm::vec3 v) { // as cmd_render.cpp writes it
    std::ostringstream s;
    s << v.x << "," << v.y << "," << v.z;
    return s.str();
}
} // namespace

image::Metadata captureMetadata(const scene::Scene& scene, const render::CameraView& camera, int spp,
                                const platform::GlInfo& gl) {
    return {
        {"Software", "conifer 0.1.0"},
        {"conifer:scene", scene.file},
        {"conifer:scene_hash", scene.contentHash},
        {"conifer:camera", "eye=" + formatVec3(camera.eye) + " target=" + formatVec3(camera.target) +
                               " fov=" + std::to_string(static_cast<double>(camera.fovYDegrees))},
        {"conifer:spp", std::to_string(spp)},
        {"conifer:backend", gl.backend},
        {"conifer:renderer", gl.renderer},
    };
}

std::string pathFrameName(int index) {
    char name[32];
    std::snprintf(name, sizeof name, "frame_%05d.png", index);
    return name;
}

int renderPathFrames(const scene::Scene& sceneIn, const std::string& pathFile, const std::string& dir,
                     const PathRenderOptions& o) {
    // Everything a user can get wrong is checked before the context and the world are built.
    const viewer::CameraPath path = viewer::loadCameraPath(pathFile);
    if (!(o.framesPerSecond > 0 && o.framesPerSecond <= 1000))
        throw InputError("--fps", "must be in (0, 1000], got " + std::to_string(o.framesPerSecond));
    const double frameCount = std::floor(path.durationSeconds() * o.framesPerSecond + 1e-9) + 1;
    if (frameCount > 100000)
        throw InputError(pathFile, "the path would give " + std::to_string(frameCount) + " frames (at most 100000)");
    const int frames = static_cast<int>(frameCount);
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec || !std::filesystem::is_directory(dir))
        throw InputError(dir, "cannot create the frames directory" + (ec ? ": " + ec.message() : std::string()));

    scene::Scene scene = sceneIn;
    if (o.width > 0) scene.image.width = o.width;
    if (o.height > 0) scene.image.height = o.height;
    if (o.samplesPerPixel > 0) scene.image.samplesPerPixel = o.samplesPerPixel;

    auto context = platform::createHeadlessContext(o.backend);
    gl::ShaderLibrary shaders{gl::defaultGlslRoot()};
    render::FrameRenderer renderer(shaders, scene);
    renderer.setLod(scene.lod); // as `render` does
    render::Supersampler supersampler(shaders);
    render::CameraView camera = render::sceneCamera(scene); // near/far from the scene
    for (int i = 0; i < frames; ++i) {
        const viewer::CameraPose pose = path.sample(static_cast<double>(i) / o.framesPerSecond);
        camera.eye = pose.eye;
        camera.target = pose.target;
        camera.fovYDegrees = pose.fovYDegrees;
        const image::LinearImage image = supersampler.render(renderer, camera, scene.image.width,
                                                             scene.image.height, scene.image.samplesPerPixel);
        image::writeImage((std::filesystem::path(dir) / pathFrameName(i)).string(), image,
                          captureMetadata(scene, camera, scene.image.samplesPerPixel, context->info()));
        if (o.progress) o.progress(i + 1, frames);
    }
    for (const std::string& e : context->takeErrors()) std::fprintf(stderr, "conifer: warning: %s\n", e.c_str());
    return frames;
}

} // namespace conifer::app
