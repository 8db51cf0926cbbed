// Needs a headless GL context: renderPathFrames writes one PNG per frame of a camera path,
// each the same image (and metadata) as a direct render of the path's pose at that time.
#include "app/render_path.hpp"
#include "core/error.hpp"
#include "gl/shader_library.hpp"
#include "image/image_file.hpp"
#include "render/offscreen.hpp"
#include "viewer/camera_path.hpp"

#include <filesystem>
#include <gtest/gtest.h>
#include <unistd.h>

using namespace conifer;
namespace fs = std::filesystem;

namespace {
struct TempDir {
    fs::path path = fs::temp_directory_path() / ("conifer_render_path_" + std::to_string(::getpid()));
    TempDir() { fs::create_directories(path); }
    ~TempDir() { fs::remove_all(path); }
};

viewer::CameraPath twoKeyframes() {
    viewer::CameraPath p;
    p.scene = "default.json";
    p.keyframes = {{0, {{0, 60, 260}, {0, 20, 0}, 45}}, {1, {{40, 50, 200}, {0, 20, 0}, 50}}};
    return p;
}
} // namespace

TEST(RenderPathGl, FramesMatchDirectRendersOfTheSampledPose) {
    TempDir tmp;
    const fs::path pathFile = tmp.path / "path.json";
    const viewer::CameraPath path = twoKeyframes();
    viewer::saveCameraPath(pathFile, path);
    // A few trees (explicit needles): fast under llvmpipe, and more than terrain to compare.
    const scene::Scene scene = scene::loadScene(scene::defaultAssetsRoot() / "scenes" / "small_forest.json");
    app::PathRenderOptions o;
    o.samplesPerPixel = 2; // the supersampled path, as `render` takes it
    o.width = 64;
    o.height = 36;
    o.framesPerSecond = 2; // t = 0, 0.5, 1
    int progressCalls = 0;
    o.progress = [&](int done, int total) {
        ++progressCalls;
        EXPECT_EQ(total, 3);
        EXPECT_EQ(done, progressCalls);
    };
    const fs::path frames = tmp.path / "frames" / "nested"; // created
    ASSERT_EQ(app::renderPathFrames(scene, pathFile.string(), frames.string(), o), 3);
    EXPECT_EQ(progressCalls, 3);
    for (int i = 0; i < 3; ++i) ASSERT_TRUE(fs::exists(frames / app::pathFrameName(i))) << i;
    EXPECT_FALSE(fs::exists(frames / app::pathFrameName(3)));

    // Frame 1 (t = 0.5) against a direct render of path.sample(0.5), both through PNG.
    const viewer::CameraPose mid = path.sample(0.5);
    auto context = platform::createHeadlessContext();
    gl::ShaderLibrary shaders{gl::defaultGlslRoot()};
    render::FrameRenderer renderer(shaders, scene);
    renderer.setLod(scene.lod);
    render::Supersampler supersampler(shaders);
    render::CameraView cam = render::sceneCamera(scene);
    cam.eye = mid.eye;
    cam.target = mid.target;
    cam.fovYDegrees = mid.fovYDegrees;
    const fs::path direct = tmp.path / "direct.png";
    image::writeImage(direct.string(), supersampler.render(renderer, cam, 64, 36, 2),
                      app::captureMetadata(scene, cam, 2, context->info()));
    const image::LinearImage a = image::readImage((frames / app::pathFrameName(1)).string());
    const image::LinearImage b = image::readImage(direct.string());
    ASSERT_EQ(a.width, 64);
    ASSERT_EQ(a.height, 36);
    EXPECT_EQ(a.rgba, b.rgba);
    // And the frames differ from each other (the camera moved).
    EXPECT_NE(image::readImage((frames / app::pathFrameName(0)).string()).rgba, a.rgba);

    // Metadata: the keys of `conifer render`, the sampled camera.
    const image::Metadata meta = image::readMetadata((frames / app::pathFrameName(1)).string());
    for (const char* key : {"conifer:scene", "conifer:scene_hash", "conifer:camera", "conifer:spp",
                            "conifer:backend", "conifer:renderer"})
        EXPECT_TRUE(meta.count(key)) << key;
    // The eye and fov are linear in t; the target follows the nlerp'd view direction.
    const std::string camera = meta.at("conifer:camera");
    EXPECT_EQ(camera.rfind("eye=20,55,230 target=", 0), 0u) << camera;
    EXPECT_NE(camera.find(" fov=47.500000"), std::string::npos) << camera;
    EXPECT_EQ(meta, image::readMetadata(direct.string()));
}

TEST(RenderPathGl, BadInputIsAnInputErrorBeforeAnyWork) {
    TempDir tmp;
    const scene::Scene scene = scene::loadDefaultScene();
    EXPECT_THROW(app::renderPathFrames(scene, (tmp.path / "missing.json").string(), tmp.path.string()), InputError);
    const fs::path pathFile = tmp.path / "path.json";
    viewer::saveCameraPath(pathFile, twoKeyframes());
    app::PathRenderOptions o;
    o.framesPerSecond = 0;
    EXPECT_THROW(app::renderPathFrames(scene, pathFile.string(), tmp.path.string(), o), InputError);
    // A "directory" below a regular file cannot be made.
    EXPECT_THROW(app::renderPathFrames(scene, pathFile.string(), (pathFile / "frames").string()), InputError);
}
