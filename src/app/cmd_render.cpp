// `conifer render`: one frame offscreen, to PNG (8-bit sRGB) or EXR (linear half float),
// with the scene hash, camera, backend and renderer in the image metadata.
#include "app/cli_util.hpp"
#include "app/render_path.hpp"
#include "gl/objects.hpp"
#include "gl/shader_library.hpp"
#include "image/image_file.hpp"
#include "platform/gl_context.hpp"
#include "render/frame_renderer.hpp"
#include "render/lod.hpp"
#include "render/offscreen.hpp"
#include "render/tree_pass.hpp"
#include "scene/scene.hpp"
#include "world/level0_budget.hpp"
#include "world/world.hpp"

#include <algorithm>
#include <chrono>
#include <map>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

namespace conifer::app {

namespace {

constexpr int kNotGiven = -2147483647;

struct RenderOptions {
    std::string path, framesDir;
    double fps = 30;
    std::string scene;
    std::string output;
    std::string size;
    int spp = kNotGiven;
    std::string backend = "auto";
    std::string eye, target;
    double fov = 0;
    bool stats = false;
    std::string level;
    double lim1 = -1, lim2 = -1, lim3 = -1;
    double maxLevel0Seconds = 1800;
    bool cpuLod = false, gpuLod = false;
    std::string crownOcclusion;
    double crownResolution = -1; // -1: the scene's lod.crown_resolution
    bool countMarches = false;
    bool noSplat = false;
    int timeFrames = 0;
    std::string timeCrownOcclusion;
};

// Seed §5.1 counts as JSON.
nlohmann::json countsJson(const forest::TreeCounts& c) {
    return {{"branches", c.twigs}, {"cones", c.cones}, {"needles", c.needles},
            {"wood_segments", c.segments()}};
}


int runRender(const RenderOptions& o) {
    const auto start = std::chrono::steady_clock::now();
    scene::Scene scene = o.scene.empty() ? scene::loadDefaultScene() : scene::loadScene(o.scene);
    if (!o.eye.empty()) scene.camera.eye = parseVec3("--eye", o.eye);
    if (!o.target.empty()) scene.camera.target = parseVec3("--target", o.target);
    if (o.fov != 0) {
        if (!(o.fov >= 1 && o.fov <= 170)) throw InputError("--fov", "must be in [1, 170] degrees");
        scene.camera.fovDegrees = o.fov;
    }
    if (scene.camera.eye == scene.camera.target) throw InputError("--eye/--target", "eye and target must differ");
    if (!o.size.empty()) std::tie(scene.image.width, scene.image.height) = parseSize("--size", o.size);
    if (o.spp != kNotGiven) {
        if (o.spp < 1 || o.spp > 4096) throw InputError("--spp", "must be in 1..4096");
        scene.image.samplesPerPixel = o.spp;
    }
    if (!o.level.empty()) {
        render::parseLodLevel(o.level, "--level"); // 0 = explicit needles, 1..4, auto
        scene.lod.level = o.level;
    }
    // Limits in metres of eye distance (seed §4.1.4); 0 = the default rule (render/lod.hpp).
    if (o.lim1 != -1) {
        if (!(o.lim1 >= 0 && o.lim1 <= 1e6)) throw InputError("--lim1", "must be in [0, 1e6] metres");
        scene.lod.lim1World = o.lim1;
    }
    if (o.lim2 != -1) {
        if (!(o.lim2 >= 0 && o.lim2 <= 1e6)) throw InputError("--lim2", "must be in [0, 1e6] metres");
        scene.lod.lim2World = o.lim2;
    }
    if (scene.lod.lim1World > 0 && scene.lod.lim2World > 0 && scene.lod.lim2World < scene.lod.lim1World)
        throw InputError("--lim2", "must not be less than lim1");
    if (o.lim3 != -1) {
        if (!(o.lim3 >= 0 && o.lim3 <= 1e6)) throw InputError("--lim3", "must be in [0, 1e6] metres");
        scene.lod.lim3World = o.lim3;
    }
    if (scene.lod.lim3World > 0 && scene.lod.lim3World < std::max(scene.lod.lim1World, scene.lod.lim2World))
        throw InputError("--lim3", "must not be less than lim1 and lim2");
    if (!o.crownOcclusion.empty()) {
        if (o.crownOcclusion != "cull" && o.crownOcclusion != "layer" && o.crownOcclusion != "off")
            throw InputError("--crown-occlusion", "expected cull, layer or off, got '" + o.crownOcclusion + "'");
        scene.lod.crownOcclusion = o.crownOcclusion;
    }
    if (o.noSplat) scene.lod.splatSubPixel = false;
    if (o.crownResolution != -1) {
        render::FrameRenderer::checkCrownResolution(o.crownResolution, "--crown-resolution");
        scene.lod.crownResolution = o.crownResolution;
    }
    if (!o.path.empty()) {
        // A camera path rendered headless to a folder of frames (for a video or the bench).
        if (o.framesDir.empty()) throw InputError("--path", "needs --frames DIR, the folder for the frames");
        if (!o.output.empty()) throw InputError("--output", "not used with --path (frames go to --frames DIR)");
        PathRenderOptions options;
        options.backend = platform::parseBackend(o.backend);
        options.framesPerSecond = o.fps;
        options.width = scene.image.width;
        options.height = scene.image.height;
        options.samplesPerPixel = scene.image.samplesPerPixel;
        ProgressBar progress("frames");
        options.progress = [&](int d, int t) { progress.update(d, t); };
        const int frames = renderPathFrames(scene, o.path, o.framesDir, options);
        std::cout << nlohmann::json{{"path", o.path}, {"frames", frames}, {"dir", o.framesDir}}.dump(2) << "\n";
        return 0;
    }
    if (o.output.empty()) throw InputError("--output", "required: the image to write (.png or .exr)");
    // Check the output path before any work: a typo must not cost a long render.
    const std::filesystem::path out(o.output);
    const std::string ext = out.extension().string();
    if (ext != ".png" && ext != ".exr") throw InputError(o.output, "output must end in .png or .exr");
    std::error_code ec;
    const auto dir = out.parent_path().empty() ? std::filesystem::path(".") : out.parent_path();
    if (!std::filesystem::is_directory(dir, ec)) throw InputError(o.output, "directory '" + dir.string() + "' does not exist");

    // Start-up, timed in parts for --stats: the world (grammars derived, trees walked, the
    // forest placed), then the renderer's GPU data and the levels' tables.
    const auto worldStart = std::chrono::steady_clock::now();
    world::World world = world::buildWorld(scene);
    const double worldMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - worldStart).count();
    // Level 0 says how long it would take before it starts, and refuses past the limit.
    const world::Level0Estimate level0 = world::estimateLevel0(world, scene.image.samplesPerPixel);
    if (scene.lod.level == "0") {
        if (level0.seconds > o.maxLevel0Seconds)
            throw InputError("--level 0", "would take " + world::describeLevel0(level0) +
                                              ", over --max-level0-seconds " + std::to_string(static_cast<long>(o.maxLevel0Seconds)) +
                                              "; use a level > 0 or auto, or raise the limit to run it anyway");
        if (level0.seconds > 10) std::cerr << "conifer: level 0: " << world::describeLevel0(level0) << "\n";
    }
    auto context = platform::createHeadlessContext(platform::parseBackend(o.backend));
    gl::ShaderLibrary shaders{gl::defaultGlslRoot()};
    const auto rendererStart = std::chrono::steady_clock::now();
    render::FrameRenderer renderer(shaders, scene, std::move(world));
    renderer.setLod(scene.lod);
    if (o.cpuLod && o.gpuLod) throw InputError("--cpu-lod", "cannot be combined with --gpu-lod");
    renderer.setLodPath(o.cpuLod   ? render::FrameRenderer::LodPath::Cpu
                        : o.gpuLod ? render::FrameRenderer::LodPath::Gpu
                                   : render::FrameRenderer::LodPath::Auto);
    if (o.countMarches) renderer.setCountMarches(true);
    glFinish();
    const double rendererMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - rendererStart).count();
    render::Supersampler supersampler(shaders);
    ProgressBar progress("render");
    const render::CameraView camera = render::sceneCamera(scene);
    image::LinearImage image = supersampler.render(renderer, camera, scene.image.width, scene.image.height,
                                                   scene.image.samplesPerPixel,
                                                   [&](int d, int t) { progress.update(d, t); });
    const double totalMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();

    // --time-frames N: N more frames of the same view (1 spp) per crown-occlusion mode, the
    // modes interleaved frame by frame so that a loaded machine slows each alike.
    nlohmann::json timing;
    if (o.timeFrames > 0) {
        std::vector<std::string> modes;
        std::string list = o.timeCrownOcclusion.empty() ? scene.lod.crownOcclusion : o.timeCrownOcclusion;
        for (std::size_t a = 0; a <= list.size();) {
            const std::size_t b = std::min(list.find(',', a), list.size());
            modes.push_back(list.substr(a, b - a));
            render::parseCrownOcclusion(modes.back(), "--time-crown-occlusion");
            a = b + 1;
        }
        render::RenderTarget target(scene.image.width, scene.image.height);
        std::map<std::string, std::vector<double>> ms;
        std::map<std::string, nlohmann::json> last;
        scene::LodSettings lod = scene.lod;
        for (int f = 0; f < o.timeFrames; ++f)
            for (const std::string& m : modes) {
                lod.crownOcclusion = m;
                renderer.setLod(lod);
                renderer.render(camera, target);
                const auto& s = renderer.stats();
                ms[m].push_back(s.cpuMs);
                last[m] = {{"fragments_shaded", s.fragmentsShaded},
                           {"tree_marches", s.treeMarches < 0 ? nlohmann::json(nullptr) : nlohmann::json(s.treeMarches)},
                           {"tree_marches_culled",
                            s.treeMarchesCulled < 0 ? nlohmann::json(nullptr) : nlohmann::json(s.treeMarchesCulled)}};
            }
        renderer.setLod(scene.lod);
        renderer.render(camera, target); // the stats below: a frame of the scene's own mode
        for (auto& [m, v] : ms) {
            std::vector<double> sorted = v;
            std::sort(sorted.begin(), sorted.end());
            nlohmann::json j = last[m];
            j["frames_ms"] = v;
            j["median_ms"] = sorted[sorted.size() / 2];
            timing[m] = j;
        }
    }

    const auto& info = context->info();
    const image::Metadata meta = captureMetadata(scene, camera, scene.image.samplesPerPixel, info);
    image::writeImage(o.output, image, meta);
    for (const std::string& e : context->takeErrors()) std::cerr << "conifer: warning: " << e << "\n";

    if (o.stats) {
        const auto& s = renderer.stats();
        nlohmann::json j = {
            {"output", o.output},
            {"width", scene.image.width},
            {"height", scene.image.height},
            {"spp", scene.image.samplesPerPixel},
            {"backend", info.backend},
            {"renderer", info.renderer},
            {"terrain_triangles", s.terrainTriangles},
            {"terrain_mountains", scene.terrain.mountains},
            {"draw_calls", s.drawCalls},
            {"geometry_bytes", s.geometryBytes},
            {"frame_cpu_ms", s.cpuMs},
            {"frame_gpu_ms", s.gpuMs},
            {"fragments_shaded", s.fragmentsShaded < 0 ? nlohmann::json(nullptr) : nlohmann::json(s.fragmentsShaded)},
            {"time_to_image_ms", totalMs},
            {"level", s.level < 0 ? nlohmann::json("auto") : nlohmann::json(s.level)},
            {"lod", {{"lim1_m", s.lim1World}, {"lim2_m", s.lim2World}, {"lim3_m", s.lim3World}, {"fade_band", scene.lod.fadeBand},
                     {"trees_level", {s.treesPerLevel[0], s.treesPerLevel[1], s.treesPerLevel[2], s.treesPerLevel[3],
                                      s.treesPerLevel[4]}},
                     {"tree_volumes", s.treeVolumes},
                     {"tree_splats", s.treeSplats},
                     {"crown_occlusion", scene.lod.crownOcclusion},
                     {"crown_resolution", s.crownResolution},
                     {"tree_marches", s.treeMarches < 0 ? nlohmann::json(nullptr) : nlohmann::json(s.treeMarches)},
                     {"tree_marches_culled", s.treeMarchesCulled < 0 ? nlohmann::json(nullptr) : nlohmann::json(s.treeMarchesCulled)},
                     {"trees_fading", s.treesFading}, {"trees_culled", s.treesCulled},
                     {"proxies_drawn", s.proxiesDrawn}, {"needle_strips", s.needleStrips},
                     {"cone_points", s.conePoints}, {"cones_resolved", s.conesResolved},
                     {"twig_strips", s.twigStrips}, {"wood_strips", s.woodStrips},
                     {"trees_crossing_frustum", s.treesCrossing}, {"clusters_tested", s.clustersTested},
                     {"clusters_culled", s.clustersCulled}, {"proxies_culled", s.proxiesCulled},
                     {"gpu_driven", s.gpuLod}, {"submit_ms", s.submitMs},
                     {"instance_bytes", s.lodInstanceBytes}, {"gpu_frame_bytes", s.lodFrameBytes},
                     {"prototype_bytes", s.lodPrototypeBytes}, {"geometry_bytes", s.lodGeometryBytes},
                     {"volume_atlas_bytes", s.lodVolumeAtlasBytes}}},
            {"trees_requested", renderer.world().treesRequested},
            {"trees_placed", renderer.world().instances.size()},
            {"trees_random_requested", renderer.world().placement.requested},
            {"trees_random_placed", renderer.world().placement.placed},
            {"placement_message", renderer.world().placement.message},
            {"landscape", countsJson(renderer.world().landscapeCounts)},
            {"tree_geometry_bytes", s.treeGeometryBytes},
            {"tree_instance_bytes", s.instanceBytes},
            {"tree_draw_calls", s.treeDrawCalls},
            {"needles_drawn", s.needlesDrawn},
            {"segments_drawn", s.segmentsDrawn},
            {"tree_triangles", s.treeTriangles},
        };
        nlohmann::json prototypes = nlohmann::json::array();
        for (const world::Prototype& p : renderer.world().prototypes) {
            nlohmann::json pj = countsJson(p.counts);
            pj["name"] = p.name;
            pj["height_m"] = p.woodHeightWorld;
            pj["segment_bytes_cpu"] = p.bytes.segmentBytes;
            pj["twig_bytes_cpu"] = p.bytes.twigBytes;
            pj["instances"] = std::count_if(renderer.world().instances.begin(), renderer.world().instances.end(),
                                            [&](const forest::TreeInstance& t) {
                                                return &renderer.world().prototypes[t.prototype] == &p;
                                            });
            prototypes.push_back(pj);
        }
        j["prototypes"] = prototypes;
        const render::NeedleTableCache& tables = renderer.tableCache();
        j["startup"] = {{"world_ms", worldMs},
                        {"renderer_ms", rendererMs},
                        {"lod_pass_ms", renderer.lodPassBuildMs()},
                        {"tables_ms", tables.milliseconds()},
                        {"tables_computed", tables.computed()},
                        {"tables_from_disk", tables.diskHits()},
                        {"tables_shared", tables.memoryHits()},
                        {"table_cache_dir", tables.dir().string()},
                        // Levels 2 and 3's crown overlap tables (render/crown_overlap.hpp), part of tables_ms.
                        {"crown_tables_ms", tables.crownOverlapMilliseconds()},
                        {"crown_tables_computed", tables.crownOverlapComputed()},
                        // Level 4's per-prototype tables (render/tree_volume_cache.hpp).
                        {"tree_tables_ms", tables.treeVolumes().milliseconds()},
                        {"tree_tables_computed", tables.treeVolumes().computed()},
                        {"tree_tables_from_disk", tables.treeVolumes().diskHits()},
                        {"tree_tables_shared", tables.treeVolumes().memoryHits()},
                        {"total_ms", worldMs + rendererMs}};
        j["level0_estimate_s"] = level0.seconds;
        if (!timing.is_null()) j["timing"] = timing;
        j["tree_instance_bytes_each"] = sizeof(render::TreeInstanceGpu);
        std::cout << j.dump(2) << "\n";
    }
    return 0;
}

} // namespace

void addRenderCommand(CLI::App& app, Action& action) {
    auto o = std::make_shared<RenderOptions>();
    CLI::App* cmd = app.add_subcommand("render", "Render one frame offscreen to PNG or EXR");
    cmd->add_option("scene", o->scene, "Scene file (JSON); default: assets/scenes/default.json");
    cmd->add_option("-o,--output", o->output, "Output image, .png (8-bit sRGB) or .exr (linear)");
    cmd->add_option("--path", o->path, "Render a camera path (JSON, recorded by `conifer view`) instead");
    cmd->add_option("--frames", o->framesDir, "With --path: folder for frame_00000.png, ...");
    cmd->add_option("--fps", o->fps, "With --path: frames per second of path time")->capture_default_str();
    cmd->add_option("--size", o->size, "Image size WxH (overrides the scene)");
    cmd->add_option("--spp", o->spp, "Jittered samples per pixel, averaged in linear float");
    cmd->add_option("--backend", o->backend, "Headless GL backend: auto, egl or osmesa")->capture_default_str();
    cmd->add_option("--eye", o->eye, "Camera position x,y,z (overrides the scene)");
    cmd->add_option("--target", o->target, "Camera target x,y,z (overrides the scene)");
    cmd->add_option("--fov", o->fov, "Vertical field of view in degrees (overrides the scene)");
    cmd->add_option("--level", o->level,
                    "Level of detail: auto (by distance), 0 explicit needles, 1 needle strips, 2 needle cones, 3 twigs, 4 whole trees");
    cmd->add_option("--lim1", o->lim1, "Eye distance (m) from which level 2 replaces level 1; 0 = derived");
    cmd->add_option("--lim2", o->lim2, "Eye distance (m) from which level 3 replaces level 2; 0 = derived");
    cmd->add_option("--lim3", o->lim3, "Eye distance (m) from which level 4 (the whole tree) replaces level 3; 0 = derived");
    cmd->add_flag("--stats", o->stats, "Print counts and timings as JSON");
    cmd->add_option("--crown-occlusion", o->crownOcclusion,
                    "Level 4's crowns: off (back to front; default), layer (front to back through a tree layer), cull "
                    "(the layer, hidden crowns not marched)");
    cmd->add_option("--crown-resolution", o->crownResolution,
                    "Level 4's crowns drawn at this fraction of the image's resolution per axis, 0.0625..1, through a "
                    "tree layer upsampled along depth edges (default: the scene's lod.crown_resolution, 1)");
    cmd->add_flag("--no-splat", o->noSplat,
                  "Level 4's trees of one pixel drawn as one-pixel proxies instead of splatted (lod.splat_sub_pixel false)");
    cmd->add_option("--time-frames", o->timeFrames,
                    "With --stats: time this many more frames of the view (1 spp), per mode of --time-crown-occlusion");
    cmd->add_option("--time-crown-occlusion", o->timeCrownOcclusion,
                    "With --time-frames: comma-separated crown-occlusion modes, timed interleaved (default: the scene's)");
    cmd->add_flag("--count-marches", o->countMarches,
                  "With --stats: count level 4's fragments that march and those the crowns in front cull (an atomic "
                  "counter per fragment: slower frames)");
    // Hidden: the CPU level path, kept to check the GPU-driven one (tests, docs/lod.md).
    cmd->add_flag("--cpu-lod", o->cpuLod, "Choose and draw the levels on the CPU (tests)")->group("");
    cmd->add_flag("--gpu-lod", o->gpuLod, "GPU-driven level frames (the default where the driver has them; tests)")->group("");
    cmd->add_option("--max-level0-seconds", o->maxLevel0Seconds,
                    "Refuse level 0 when its estimated time (needles x spp at the measured rate) is longer")
        ->capture_default_str();
    cmd->callback([&action, o] { action = [o] { return runRender(*o); }; });
}

} // namespace conifer::app
