#pragma once
// What `conifer bench` measures, without GL: scenarios (a scene file, its views, a size) and
// policies (a level-of-detail setting). The seed's own timings (§5.1, §5.2) travel with the
// scenarios they belong to, to stand beside ours in the tables.
#include "render/camera.hpp"
#include "scene/scene.hpp"

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace conifer::bench {

// One camera of a scenario.
struct BenchView {
    enum class Kind {
        SceneCamera, // the scene file's camera
        LookAway,    // the scene camera turned round: same eye, looking away from its target
        Fixed,       // `camera` below (a fly-through sample)
    };
    std::string name;
    Kind kind = Kind::SceneCamera;
    render::CameraView camera; // for Kind::Fixed
    // The next frames of a camera motion after `camera`, kFrameSeconds apart (Kind::Fixed
    // only): the bench renders them too, to measure flicker. Empty: a still view.
    std::vector<render::CameraView> following;
};

// The frame step of the camera motions the bench measures flicker along (30 frames/s).
constexpr double kFrameSeconds = 1.0 / 30.0;

// A level-of-detail policy. It goes to the renderer only through scene::LodSettings
// (level "0".."3" / "auto", lim1World / lim2World), so that the bench measures whatever
// the renderer does with them.
struct Policy {
    std::string name;            // "level0", "level1".., "auto", "auto_lim_x0.5", ...
    std::string level = "auto";  // scene.lod.level
    double lim1World = 0;        // metres; 0 = derived (render/lod.hpp)
    double lim2World = 0;
    // > 0: lim1/lim2 are this factor times the derived limits of the scene's first
    // prototype at the bench size (resolved when the scenario runs; 0 = use lim*World).
    double derivedLimitScale = 0;
    // false: every twig cluster of trees crossing the frustum is drawn (FrameRenderer::
    // setClusterCulling), to measure what the culling saves, side by side with "auto".
    bool clusterCulling = true;
    // true: the CPU level path (FrameRenderer::setCpuLod), side by side with the GPU-driven
    // frames of "auto" (render/gpu_lod.hpp): what the CPU submission costs per tree.
    bool cpuLod = false;
};

struct Scenario {
    std::string name;   // unique, e.g. "5.2 36 trees"
    std::string group;  // "5.1", "5.2", "flythrough", "large", "resolution", "look_away"
    std::filesystem::path sceneFile;
    std::vector<BenchView> views;      // at least one
    double sizeFactor = 1;             // image size = this x the bench size (resolution group)
    std::vector<std::string> policies; // policy names to run; empty: all of the suite's
    std::optional<double> paperSeconds; // the seed's time for this scene (its hardware)
    // > 0: this scenario's level-0 references at this many samples a pixel instead of the
    // suite's (the species group: a mature tree's 64-spp reference takes ~25-55 min here).
    int referenceSpp = 0;
    // > 0: every policy of this scenario draws with these limits in metres (scene lod.lim2 /
    // lod.lim3), e.g. the 10 000-tree stand at the default scene's, where the derived ones
    // put every tree at level 3 and a frame takes over half an hour here.
    double lim2World = 0, lim3World = 0;
    // The level the reference is rendered at (at the reference spp): "0", explicit needles,
    // the truth; or a cheaper level where level 0 cannot be afforded (the default forest,
    // 8.6e9 needles: level 2), stated as such in every record (Record::referenceLevel).
    std::string referenceLevel = "0";
};

struct Suite {
    std::vector<Scenario> scenarios;
    std::vector<Policy> policies;
    int width = 640, height = 360; // bench size
    int warmupFrames = 2;
    int timedFrames = 10;
    int referenceSpp = 64;
    // A scenario whose level-0 work (its references and the level0 policy's frames,
    // world::estimateLevel0) would take longer than this is run without level 0 and without
    // a reference: the level0 record and the other policies' errors are null, with the reason
    // (Record::level0SkipReason). `conifer bench --max-level0-seconds`.
    double maxLevel0Seconds = 600;
};

// The level-0 samples (frames of one sample a pixel) that a scenario costs without a cache:
// each frame of each view at the reference spp, and where level0 is among its policies its
// warm-up and timed frames per view and its one-sample images (one per frame of each view).
int level0SamplesPerPixel(const Suite& suite, const Scenario& scenario);

// `quick`: one §5.1 and one §5.2 scenario, level 0 and auto, 320x180, 1 + 3 frames, reference
// 16 spp (a smoke run; under a minute on llvmpipe with 2 cores).
// Full: §5.1 (7 scenes), §5.2 (8 scenes), the fly-through over 204 trees (`flythroughSamples`
// poses of assets/paths/paper_5_2_204_trees_flythrough.json, or built-in keyframes when that
// file is missing: `flythroughFromFile` says which), 1,000 and 10,000 trees, three sizes,
// and the 204-tree scene looked at away from the forest; policies level0..3, auto at the
// derived limits and at 0.5x and 2x of them.
// The quick suite's 36-tree view moves: it is the scene camera followed by one frame of a
// walk towards its target (1.4 m/s), so that the smoke run measures flicker too.
// `flickerFrames`: frames of each fly-through sample (itself and the ones after it, 1/30 s
// apart; 1 = a still view, no flicker).
Suite quickSuite(const std::filesystem::path& assetsRoot);
Suite fullSuite(const std::filesystem::path& assetsRoot, int flythroughSamples = 6,
                bool* flythroughFromFile = nullptr, int flickerFrames = 6);

// Keeps the scenarios whose group or name is in `only` (comma-separated; empty keeps all).
// Throws InputError("--only", ...) naming an unknown entry.
void filterScenarios(Suite& suite, const std::string& only);

// The fly-through poses: `samples` evenly spaced times over the path in `pathFile` (start and
// end included), or over the built-in keyframes when the file does not exist. With
// `framesPerSample` > 1 each pose is followed by that many frames minus one, kFrameSeconds
// apart (a pose too near the end of the path's motion starts early enough for all of them
// to move: a recorded path holds its last pose).
std::vector<BenchView> flythroughViews(const std::filesystem::path& pathFile, int samples,
                                       bool* fromFile = nullptr, int framesPerSample = 1);

// `frames` cameras walking from `start` towards its target, `metresPerFrame` apart (the
// first is `start`).
std::vector<render::CameraView> walkFrames(const render::CameraView& start, int frames, float metresPerFrame);

// The camera of a view in a loaded scene.
render::CameraView viewCamera(const BenchView& view, const scene::Scene& scene);
// The view's camera and then its following frames, each with the scene's near and far planes.
std::vector<render::CameraView> viewFrames(const BenchView& view, const scene::Scene& scene);

} // namespace conifer::bench
