#include "bench/suite.hpp"

#include "core/error.hpp"
#include "viewer/camera_path.hpp"

#include <algorithm>
#include <utility>
#include <glm/geometric.hpp>
#include <sstream>

namespace conifer::bench {

namespace {

std::vector<Policy> allPolicies() {
    return {
        {"level0", "0", 0, 0, 0},
        {"level1", "1", 0, 0, 0},
        {"level2", "2", 0, 0, 0},
        {"level3", "3", 0, 0, 0},
        {"level4", "4", 0, 0, 0},
        {"auto", "auto", 0, 0, 0},
        {"auto_lim_x0.5", "auto", 0, 0, 0.5},
        {"auto_lim_x2", "auto", 0, 0, 2.0},
        {"auto_no_cluster_cull", "auto", 0, 0, 0, false},
        {"auto_cpu_lod", "auto", 0, 0, 0, true, true},
    };
}

Scenario sceneScenario(const std::filesystem::path& assets, std::string name, std::string group,
                       const std::string& file, std::optional<double> paperSeconds) {
    Scenario s;
    s.name = std::move(name);
    s.group = std::move(group);
    s.sceneFile = assets / "scenes" / file;
    s.views = {{"scene camera", BenchView::Kind::SceneCamera, {}, {}}};
    // Every level policy; the cluster-culling comparison only where trees cross the frustum.
    for (const Policy& p : allPolicies())
        if (p.clusterCulling) s.policies.push_back(p.name);
    s.paperSeconds = paperSeconds;
    return s;
}

// Used only when assets/paths/ has no recorded fly-through: a descent from the scene camera
// of paper_5_2_204_trees.json towards the forest floor, then a turn along the valley.
const viewer::CameraPath& builtinFlythrough() {
    static const viewer::CameraPath path = [] {
        viewer::CameraPath p;
        p.scene = "assets/scenes/paper_5_2_204_trees.json";
        p.keyframes = {
            {0.0, {{0, 90, 230}, {0, 15, 0}, 45}},
            {4.0, {{0, 60, 150}, {0, 10, -20}, 45}},
            {8.0, {{20, 35, 80}, {0, 8, -40}, 45}},
            {12.0, {{60, 30, 20}, {-40, 10, -60}, 45}},
        };
        return p;
    }();
    return path;
}

} // namespace

Suite quickSuite(const std::filesystem::path& assets) {
    Suite s;
    s.policies = {{"level0", "0", 0, 0, 0}, {"auto", "auto", 0, 0, 0}};
    s.width = 320;
    s.height = 180;
    s.warmupFrames = 1;
    s.timedFrames = 3;
    s.referenceSpp = 16;
    s.scenarios = {
        sceneScenario(assets, "5.1 one 16/8/16", "5.1", "paper_5_1_one_16_8_16.json", 3.0),
        sceneScenario(assets, "5.2 36 trees", "5.2", "paper_5_2_36_trees.json", 85.0),
    };
    // The 36-tree view walks (two frames at 1.4 m/s): the smoke run measures flicker too.
    Scenario& walk = s.scenarios.back();
    const scene::Scene scene = scene::loadScene(walk.sceneFile);
    BenchView view{"scene camera, walking", BenchView::Kind::Fixed, {}, {}};
    view.camera = {scene.camera.eye, scene.camera.target, static_cast<float>(scene.camera.fovDegrees)};
    const auto frames = walkFrames(view.camera, 2, static_cast<float>(1.4 * kFrameSeconds));
    view.following.assign(frames.begin() + 1, frames.end());
    walk.views = {view};
    return s;
}

Suite fullSuite(const std::filesystem::path& assets, int flythroughSamples, bool* flythroughFromFile,
                int flickerFrames) {
    Suite s;
    s.policies = allPolicies();
    // Seed §5.1: one tree 3 s, 4 s, 21 s; four trees 61 s, 26 s, 66 s, 159 s (one image each,
    // cone-tracer on the paper's hardware).
    const struct { const char* name; const char* file; double seconds; } p51[] = {
        {"5.1 one 16/8/16", "paper_5_1_one_16_8_16.json", 3},
        {"5.1 one 16/8/20", "paper_5_1_one_16_8_20.json", 4},
        {"5.1 one 24/8/16", "paper_5_1_one_24_8_16.json", 21},
        {"5.1 four 16/8/20", "paper_5_1_four_16_8_20.json", 61},
        {"5.1 four 16/8/16", "paper_5_1_four_16_8_16.json", 26},
        {"5.1 four 24/8/16", "paper_5_1_four_24_8_16.json", 66},
        {"5.1 four 24/8/20", "paper_5_1_four_24_8_20.json", 159},
    };
    for (const auto& p : p51) s.scenarios.push_back(sceneScenario(assets, p.name, "5.1", p.file, p.seconds));
    // Seed §5.2, the 1024-triangle relief.
    const struct { int trees; double seconds; } p52[] = {{36, 85},   {40, 120},  {51, 240},  {68, 380},
                                                        {85, 440},  {102, 550}, {113, 620}, {204, 1000}};
    for (const auto& p : p52)
        s.scenarios.push_back(sceneScenario(assets, "5.2 " + std::to_string(p.trees) + " trees", "5.2",
                                            "paper_5_2_" + std::to_string(p.trees) + "_trees.json", p.seconds));
    // The scene `conifer view` and `render` opened first until the forest stand became the
    // default (issue 13/17; its level 0 takes hours, the species group has it at auto):
    // 204 complex pines, every policy.
    s.scenarios.push_back(sceneScenario(assets, "small forest (old default)", "default", "small_forest_default.json", {}));
    // The default forest (assets/scenes/default.json, 10 000 trees of six prototypes, 8.6e9
    // needles), issue #17, in its own group: auto against level 4 at the scene's own limits
    // (lim2 100 m, lim3 130 m). Level 0 is skipped by its estimate, and so is its reference:
    // the check goes by time. Levels 2 and 3 are not run: one level-2 frame at 320x180 did not
    // finish in 10 min here, so neither can be faster than auto, and they would hold the whole
    // bench for hours (docs/bench.md).
    Scenario forest = sceneScenario(assets, "default forest", "forest", "default.json", {});
    forest.policies = {"level0", "level4", "auto"};
    forest.lim2World = 100; // as the scene file: a policy's own limits replace the scene's
    forest.lim3World = 130;
    s.scenarios.push_back(forest);
    // Issue #17: auto on the time-against-error front of every fixed level, in every scenario
    // that can afford them; level 1 (a strip per needle, ~30x level 2's fragments on these
    // views) only where the trees are few or small enough for its frames to take seconds.
    const std::vector<std::string> fixedAndAuto = {"level0", "level1", "level2", "level3", "level4", "auto"};
    Scenario fly = sceneScenario(assets, "fly-through 204 trees", "flythrough", "paper_5_2_204_trees.json", {});
    fly.views = flythroughViews(assets / "paths" / "paper_5_2_204_trees_flythrough.json", flythroughSamples,
                                flythroughFromFile, flickerFrames);
    // Flicker of every level along the path (each sample is followed by flickerFrames - 1
    // frames); among the trees many cross the frustum: what twig-cluster culling saves;
    // auto_lim_x0.5 mixes levels 2 and 3 here, so trees change level along the path.
    fly.policies = {"level0", "level1", "level2", "level3", "level4", "auto", "auto_lim_x0.5", "auto_no_cluster_cull"};
    s.scenarios.push_back(fly);
    for (int trees : {1000, 10000}) {
        Scenario large = sceneScenario(assets, std::to_string(trees) + " trees", "large",
                                       "bench_" + std::to_string(trees) + "_trees.json", {});
        // 10 000 trees: level 1 would draw 1.7e7 needle strips a frame; levels 2 and 3 run.
        large.policies = trees == 1000 ? fixedAndAuto
                                       : std::vector<std::string>{"level0", "level2", "level3", "level4", "auto"};
        s.scenarios.push_back(large);
    }
    // Scale (level 4, issue #14): one terrain and one view, 10^3, 10^4, 10^5 trees, mostly in the
    // far field (beyond lim3): frame time and fragments against the tree count.
    for (int trees : {1000, 10000, 100000}) {
        Scenario scale = sceneScenario(assets, "scale " + std::to_string(trees) + " trees", "scale",
                                       "bench_scale_" + std::to_string(trees) + "_trees.json", {});
        scale.policies = {"auto", "level4", "auto_cpu_lod"};
        s.scenarios.push_back(scale);
    }
    // Resolution: the 204-tree view at half, once and twice the bench size (the bench size
    // itself is the "5.2 204 trees" scenario).
    for (int factor : {-2, 2}) {
        Scenario r = sceneScenario(assets, factor < 0 ? "204 trees half size" : "204 trees double size",
                                   "resolution", "paper_5_2_204_trees.json", {});
        r.sizeFactor = factor < 0 ? 0.5 : 2.0; // of the bench size as run (--size applies)
        r.policies = fixedAndAuto;
        s.scenarios.push_back(r);
    }
    // The species (docs/species.md): each mature tree alone, every fixed level against auto at
    // the bench's reference samples (a mature tree's level 0 is 6-8 s a frame at 320x180); a
    // 100-tree piece of the stand, its reference at 4 spp, whose level 0 (8.6e7 needles, ~3 min a
    // frame) runs only under a raised --max-level0-seconds, and without level 1 (as many strips
    // as level 0 has needles). The 10 000-tree stand at the default scene's limits (lim2 100 m,
    // lim3 130 m: level 4 from above), its level 0 skipped with its estimate: against level 4,
    // as the default forest (levels 2 and 3 there take hours a frame).
    for (const auto& [name, file] : {std::pair{"species scots pine", "scots_pine.json"},
                                     std::pair{"species norway spruce", "norway_spruce.json"}}) {
        Scenario sp = sceneScenario(assets, name, "species", file, {});
        sp.policies = fixedAndAuto;
        s.scenarios.push_back(sp);
    }
    Scenario stand100 = sceneScenario(assets, "species 100-tree stand", "species", "forest_stand_100.json", {});
    stand100.policies = {"level0", "level2", "level3", "level4", "auto"};
    stand100.referenceSpp = 4;
    s.scenarios.push_back(stand100);
    Scenario stand = sceneScenario(assets, "species 10000-tree stand", "species", "forest_stand.json", {});
    stand.policies = {"level0", "level4", "auto"};
    stand.referenceSpp = 4;
    stand.lim2World = 100; // as assets/scenes/default.json
    stand.lim3World = 130;
    s.scenarios.push_back(stand);
    Scenario away = sceneScenario(assets, "204 trees looking away", "look_away", "paper_5_2_204_trees.json", {});
    away.views = {{"scene camera turned round", BenchView::Kind::LookAway, {}, {}}};
    away.policies = fixedAndAuto;
    s.scenarios.push_back(away);
    // The 204-tree stand with sun shadows and aerial perspective (README, Shadows): beside
    // "5.2 204 trees" in one run, what they cost.
    Scenario shadows = sceneScenario(assets, "204 trees shadows and atmosphere", "shadows",
                                     "paper_5_2_204_trees_shadows.json", {});
    shadows.policies = fixedAndAuto;
    s.scenarios.push_back(shadows);
    return s;
}

int level0SamplesPerPixel(const Suite& suite, const Scenario& scenario) {
    int frames = 0; // every frame of every view: the views and their camera motions
    for (const BenchView& v : scenario.views) frames += 1 + static_cast<int>(v.following.size());
    const int spp = scenario.referenceSpp > 0 ? scenario.referenceSpp : suite.referenceSpp;
    // A reference at a cheaper level costs level 0 nothing.
    int samples = scenario.referenceLevel == "0" ? frames * spp : 0;
    for (const Policy& p : suite.policies) {
        const bool runs = scenario.policies.empty() ||
                          std::find(scenario.policies.begin(), scenario.policies.end(), p.name) != scenario.policies.end();
        if (runs && p.level == "0")
            samples += static_cast<int>(scenario.views.size()) * (suite.warmupFrames + suite.timedFrames) + frames;
    }
    return samples;
}

void filterScenarios(Suite& suite, const std::string& only) {
    if (only.empty()) return;
    std::vector<std::string> wanted;
    std::stringstream in(only);
    // Scenario names hold no comma (checked in tests/bench).
    for (std::string item; std::getline(in, item, ',');)
        if (!item.empty()) wanted.push_back(item);
    for (const std::string& w : wanted) {
        const bool known = std::any_of(suite.scenarios.begin(), suite.scenarios.end(),
                                       [&](const Scenario& s) { return s.group == w || s.name == w; });
        if (!known) {
            std::string groups;
            for (const Scenario& s : suite.scenarios)
                if (groups.find("'" + s.group + "'") == std::string::npos) groups += (groups.empty() ? "'" : ", '") + s.group + "'";
            throw InputError("--only", "unknown scenario or group '" + w + "' (groups: " + groups +
                                           ", or a scenario name)");
        }
    }
    std::erase_if(suite.scenarios, [&](const Scenario& s) {
        return std::none_of(wanted.begin(), wanted.end(), [&](const std::string& w) { return s.group == w || s.name == w; });
    });
}

std::vector<BenchView> flythroughViews(const std::filesystem::path& pathFile, int samples, bool* fromFile,
                                       int framesPerSample) {
    const bool exists = std::filesystem::exists(pathFile);
    if (fromFile) *fromFile = exists;
    const viewer::CameraPath path = exists ? viewer::loadCameraPath(pathFile) : builtinFlythrough();
    const int n = std::max(1, samples);
    const int frames = std::max(1, framesPerSample);
    const double motionSeconds = (frames - 1) * kFrameSeconds;
    // A recorded path holds its last pose (viewer::PathRecorder::stop): the motion ends at the
    // first keyframe of that hold, and the last sample's frames must end there to move.
    double motionEnd = path.durationSeconds();
    for (std::size_t i = path.keyframes.size(); i-- > 1;) {
        const viewer::CameraPose& a = path.keyframes[i].pose;
        const viewer::CameraPose& b = path.keyframes[i - 1].pose;
        if (a.eye != b.eye || a.target != b.target || a.fovYDegrees != b.fovYDegrees) break;
        motionEnd = path.keyframes[i - 1].timeSeconds;
    }
    auto camera = [&](double t) {
        const viewer::CameraPose pose = path.sample(t);
        render::CameraView c;
        c.eye = pose.eye;
        c.target = pose.target;
        c.fovYDegrees = pose.fovYDegrees;
        return c;
    };
    std::vector<BenchView> views;
    for (int i = 0; i < n; ++i) {
        double t = n == 1 ? 0.0 : path.durationSeconds() * i / (n - 1);
        if (frames > 1) t = std::max(0.0, std::min(t, motionEnd - motionSeconds));
        std::ostringstream name;
        name << "path t=" << t << " s";
        BenchView v{name.str(), BenchView::Kind::Fixed, camera(t), {}};
        for (int k = 1; k < frames; ++k) v.following.push_back(camera(t + k * kFrameSeconds));
        views.push_back(v);
    }
    return views;
}

std::vector<render::CameraView> walkFrames(const render::CameraView& start, int frames, float metresPerFrame) {
    std::vector<render::CameraView> out;
    const glm::vec3 d = start.target - start.eye;
    const glm::vec3 step = glm::length(d) > 0 ? metresPerFrame * glm::normalize(d) : glm::vec3(0);
    for (int k = 0; k < frames; ++k) {
        render::CameraView c = start;
        c.eye += static_cast<float>(k) * step;
        c.target += static_cast<float>(k) * step;
        out.push_back(c);
    }
    return out;
}

render::CameraView viewCamera(const BenchView& view, const scene::Scene& scene) {
    // As render::sceneCamera (render/frame_renderer.hpp), without including GL headers here.
    render::CameraView c{scene.camera.eye, scene.camera.target, static_cast<float>(scene.camera.fovDegrees),
                         static_cast<float>(scene.camera.nearWorld), static_cast<float>(scene.camera.farWorld)};
    switch (view.kind) {
    case BenchView::Kind::SceneCamera:
        break;
    case BenchView::Kind::LookAway: {
        // Same eye, the view direction mirrored horizontally and raised above the horizon, so
        // that no tree and little terrain is in the frustum.
        glm::vec3 d = c.target - c.eye;
        d = glm::vec3(-d.x, 0.0f, -d.z);
        if (glm::length(d) < 1e-6f) d = {0, 0, 1};
        d = glm::normalize(d) + glm::vec3(0, 0.6f, 0);
        c.target = c.eye + d;
        break;
    }
    case BenchView::Kind::Fixed:
        c.eye = view.camera.eye;
        c.target = view.camera.target;
        c.fovYDegrees = view.camera.fovYDegrees;
        break;
    }
    return c;
}

std::vector<render::CameraView> viewFrames(const BenchView& view, const scene::Scene& scene) {
    std::vector<render::CameraView> frames = {viewCamera(view, scene)};
    for (const render::CameraView& f : view.following) {
        BenchView next = view;
        next.kind = BenchView::Kind::Fixed;
        next.camera = f;
        frames.push_back(viewCamera(next, scene));
    }
    return frames;
}

} // namespace conifer::bench
