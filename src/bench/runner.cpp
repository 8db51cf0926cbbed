#include "bench/runner.hpp"

#include "bench/frame_statistics.hpp"
#include "bench/reference_cache.hpp"
#include "gl/shader_library.hpp"
#include "image/image_diff.hpp"
#include "render/lod.hpp"
#include "render/offscreen.hpp"

#include <chrono>
#include <cmath>
#include <ctime>
#include <thread>

namespace conifer::bench {

namespace {

using Clock = std::chrono::steady_clock;

double msSince(Clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

std::string utcNow() {
    const std::time_t t = std::time(nullptr);
    std::tm tm{};
    gmtime_r(&t, &tm);
    char buf[32];
    std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
    return buf;
}

std::vector<const Policy*> scenarioPolicies(const Suite& suite, const Scenario& s) {
    std::vector<const Policy*> out;
    for (const Policy& p : suite.policies)
        if (s.policies.empty() || std::find(s.policies.begin(), s.policies.end(), p.name) != s.policies.end())
            out.push_back(&p);
    return out;
}

// The policy as the renderer sees it: only scene::LodSettings.
scene::LodSettings policyLod(const Policy& p, const scene::Scene& scene, const world::World& world,
                             const render::CameraView& camera, int width, int height) {
    scene::LodSettings lod = scene.lod;
    lod.level = p.level;
    lod.lim1World = p.lim1World;
    lod.lim2World = p.lim2World;
    if (p.derivedLimitScale > 0 && !world.prototypes.empty()) {
        const float pixelAngle = render::cameraMatrices(camera, width, height).pixelAngle;
        const render::LodLimits d = render::defaultLodLimits(world.prototypes[0].model, pixelAngle);
        lod.lim1World = p.derivedLimitScale * d.lim1World;
        lod.lim2World = std::max(p.derivedLimitScale * d.lim2World, lod.lim1World);
    }
    return lod;
}

} // namespace

BenchResults runBench(const RunOptions& o) {
    const auto wallStart = Clock::now();
    const Suite& suite = o.suite;
    auto context = platform::createHeadlessContext(o.backend);
    gl::ShaderLibrary shaders{gl::defaultGlslRoot()};
    render::Supersampler supersampler(shaders);
    ReferenceCache cache(o.cacheDir);

    BenchResults res;
    const platform::GlInfo& info = context->info();
    res.machine = {info.renderer, info.vendor, info.version, info.backend, cpuModel(), utcNow(),
                   std::thread::hardware_concurrency(), ""};
    if (const char* lp = std::getenv("LP_NUM_THREADS")) res.machine.lpNumThreads = lp;
    res.settings.command = o.command;
    res.settings.suite = o.suiteName;
    res.settings.width = suite.width;
    res.settings.height = suite.height;
    res.settings.warmupFrames = suite.warmupFrames;
    res.settings.timedFrames = suite.timedFrames;
    res.settings.referenceSpp = suite.referenceSpp;
    res.settings.flythroughFromFile = o.flythroughFromFile;

    const bool canCountFragments = GLAD_GL_ARB_pipeline_statistics_query != 0;
    if (!canCountFragments && o.warn)
        o.warn("GL_ARB_pipeline_statistics_query is missing: fragments_median is null");

    int total = 0, done = 0;
    for (const Scenario& s : suite.scenarios)
        total += static_cast<int>(s.views.size() * (1 + scenarioPolicies(suite, s).size()));
    auto step = [&] {
        ++done;
        if (o.progress) o.progress(done, total);
    };

    for (const Scenario& sc : suite.scenarios) {
        scene::Scene scene = scene::loadScene(sc.sceneFile);
        const int width = std::max(1, static_cast<int>(std::lround(sc.sizeFactor * suite.width)));
        const int height = std::max(1, static_cast<int>(std::lround(sc.sizeFactor * suite.height)));
        scene.image.width = width;
        scene.image.height = height;
        render::FrameRenderer renderer(shaders, scene);
        render::RenderTarget target(width, height);

        std::vector<render::CameraView> cameras;
        std::vector<image::LinearImage> references;
        for (const BenchView& v : sc.views) {
            const render::CameraView camera = viewCamera(v, scene);
            cameras.push_back(camera);
            const std::string key = referenceKey(scene, camera, width, height, suite.referenceSpp, info.renderer);
            references.push_back(cache.get(key, [&] {
                scene::LodSettings lod = scene.lod;
                lod.level = "0";
                renderer.setLod(lod);
                return supersampler.render(renderer, camera, width, height, suite.referenceSpp);
            }));
            step();
        }

        for (const Policy* p : scenarioPolicies(suite, sc)) {
            renderer.setLod(policyLod(*p, scene, renderer.world(), cameras.front(), width, height));
            renderer.setClusterCulling(p->clusterCulling);
            Record r;
            r.scenario = sc.name;
            r.group = sc.group;
            r.policy = p->name;
            r.level = p->level;
            r.width = width;
            r.height = height;
            r.views = static_cast<int>(cameras.size());
            r.trees = renderer.world().instances.size();
            r.paperSeconds = sc.paperSeconds ? *sc.paperSeconds : NAN;
            std::vector<double> frameMs, gpuMs, fragments;
            double sumSquaredRmse = 0, sumSquaredAlpha = 0, sumSsim = 0, maxAbs = 0;
            for (std::size_t v = 0; v < cameras.size(); ++v) {
                for (int i = 0; i < suite.warmupFrames; ++i) renderer.render(cameras[v], target);
                glFinish();
                for (int i = 0; i < suite.timedFrames; ++i) {
                    const auto t0 = Clock::now();
                    renderer.render(cameras[v], target);
                    glFinish();
                    frameMs.push_back(msSince(t0));
                    if (renderer.stats().gpuMs >= 0) gpuMs.push_back(renderer.stats().gpuMs);
                    // The renderer counts each frame's fragment shader invocations itself.
                    if (renderer.stats().fragmentsShaded >= 0)
                        fragments.push_back(static_cast<double>(renderer.stats().fragmentsShaded));
                }
                const render::FrameStats& st = renderer.stats();
                r.treesDrawnMean += static_cast<double>(st.level == 0 ? r.trees : st.trees) / cameras.size();
                for (int l = 0; l < 4; ++l) r.treesPerLevelMean[l] += static_cast<double>(st.treesPerLevel[l]) / cameras.size();
                for (int l = 1; l < 4; ++l) r.lodDrawn = r.lodDrawn || st.treesPerLevel[l] > 0;
                r.lim1World = st.lim1World;
                r.lim2World = st.lim2World;
                // The policy's own image at one sample per pixel, as a frame of the viewer
                // would show it, against the level-0 many-sample reference.
                const image::LinearImage img = supersampler.render(renderer, cameras[v], width, height, 1);
                const image::DiffResult d = image::diffImages(img, references[v], image::DiffThresholds{},
                                                              p->name, "reference");
                sumSquaredRmse += d.rmse * d.rmse;
                sumSquaredAlpha += d.alphaRmse * d.alphaRmse;
                sumSsim += d.ssim;
                maxAbs = std::max(maxAbs, d.maxAbs);
                step();
            }
            const double n = static_cast<double>(cameras.size());
            r.frames = static_cast<int>(frameMs.size());
            r.frameMsMedian = median(frameMs);
            r.frameMsP95 = percentile(frameMs, 95);
            r.gpuMsMedian = gpuMs.empty() ? NAN : median(gpuMs);
            r.fragmentsMedian = fragments.empty() ? NAN : median(fragments);
            r.rmse = std::sqrt(sumSquaredRmse / n);
            // PSNR of the pooled RMSE (image/image_diff.hpp's definition, peak 1 in linear
            // radiance); +inf for identical images becomes null in JSON.
            r.psnrDb = r.rmse > 0 ? 20.0 * std::log10(1.0 / r.rmse) : INFINITY;
            r.ssim = sumSsim / n;
            r.alphaRmse = std::sqrt(sumSquaredAlpha / n);
            r.maxAbs = maxAbs;
            res.records.push_back(r);
        }
        if (o.warn)
            for (const std::string& e : context->takeErrors()) o.warn(sc.name + ": GL: " + e);
    }
    computeSpeedups(res.records);
    res.settings.referencesCached = cache.hits();
    res.settings.referencesRendered = cache.misses();
    res.settings.wallSeconds = msSince(wallStart) / 1000.0;
    return res;
}

} // namespace conifer::bench
