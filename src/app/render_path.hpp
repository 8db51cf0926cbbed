#pragma once
// Headless rendering of a camera path (viewer/camera_path.hpp) to a folder of PNGs, through
// the same capture path as `conifer render`: Supersampler -> image::writeImage with the same
// metadata keys. Also the metadata used by the viewer's screenshots.
#include "image/image_file.hpp"
#include "platform/gl_context.hpp"
#include "render/camera.hpp"
#include "scene/scene.hpp"

#include <functional>
#include <string>

namespace conifer::app {

// The metadata `conifer render` writes: Software, conifer:scene, conifer:scene_hash,
// conifer:camera ("eye=x,y,z target=x,y,z fov=F"), conifer:spp, conifer:backend,
// conifer:renderer.
image::Metadata captureMetadata(const scene::Scene& scene, const render::CameraView& camera, int spp,
                                const platform::GlInfo& gl);

struct PathRenderOptions {
    platform::Backend backend = platform::Backend::Auto;
    int width = 0, height = 0;   // 0: the scene's image size
    int samplesPerPixel = 0;     // 0: the scene's
    double framesPerSecond = 30; // frame i shows the path at t = i / fps
    std::function<void(int done, int total)> progress;
};

// Renders frames i = 0 .. floor(duration * fps) (at least one) of the path in `pathFile`
// into `dir` (created if missing) as frame_00000.png, frame_00001.png, ...; a path.json copy
// is not written. Returns the number of frames written. Errors: InputError for the path file
// (file and key), a directory that cannot be made, fps outside (0, 1000], more than 100000
// frames; GlUnavailable without a headless context.
int renderPathFrames(const scene::Scene& scene, const std::string& pathFile, const std::string& dir,
                     const PathRenderOptions& options = {});

// Frame file name: frame_00012.png.
std::string pathFrameName(int index);

} // namespace conifer::app
