#include "bench/runner.hpp"

#include "bench/frame_statistics.hpp"
#include "bench/reference_cache.hpp"
#include "bench/tree_metrics.hpp"
#include "gl/shader_library.hpp"
#include "image/image_diff.hpp"
#include "render/lod.hpp"
#include "render/offscreen.hpp"
#include "world/level0_budget.hpp"

#include <chrono>
#include <glm/gtc/packing.hpp>
#include <cmath>
#include <ctime>
#include <optional>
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

// The values a half-float EXR holds (the reference cache's format).
void roundToHalf(image::LinearImage& img) {
    for (float& x : img.rgba) x = glm::unpackHalf1x16(glm::packHalf1x16(x));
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
        if (sc.lim2World > 0) scene.lod.lim2World = sc.lim2World;
        if (sc.lim3World > 0) scene.lod.lim3World = sc.lim3World;
        const int referenceSpp = sc.referenceSpp > 0 ? sc.referenceSpp : suite.referenceSpp;
        // Level 0 says before it starts how long it would take (its needles, not the image
        // size, bound it: world/level0_budget.hpp); past the bench's limit the scenario runs
        // without it and without a reference, every error null with the estimate as reason.
        world::World world = world::buildWorld(scene);
        const world::Level0Estimate level0 = world::estimateLevel0(world, level0SamplesPerPixel(suite, sc));
        std::string skipReason;
        const bool level0Reference = sc.referenceLevel == "0";
        if (level0.seconds > suite.maxLevel0Seconds) {
            // "level 0 would take about 2.1 h here (8.59e+07 needles x 9 spp at ...), over ..."
            std::string estimate = world::describeLevel0(level0);
            estimate.insert(std::min(estimate.find(" ("), estimate.size()), " here");
            skipReason = "level 0 would take " + estimate + ", over the bench's --max-level0-seconds " +
                         std::to_string(static_cast<long long>(suite.maxLevel0Seconds)) +
                         (level0Reference ? ": neither level 0 nor the reference was rendered"
                                          : ": level 0 was not rendered (the reference is level " + sc.referenceLevel +
                                                " at " + std::to_string(referenceSpp) + " spp)");
            if (o.warn) o.warn(sc.name + ": " + skipReason);
        }
        // A reference at a cheaper level does not need level 0.
        const bool withReference = skipReason.empty() || !level0Reference;
        render::FrameRenderer renderer(shaders, scene, std::move(world));
        render::RenderTarget target(width, height);
        // The same scene without its trees: the backgrounds the tree mask and the tree signal
        // are measured against (bench/tree_metrics.hpp). Level 0, as the renderer starts.
        std::optional<render::FrameRenderer> bare;
        if (withReference) {
            world::World bareWorld = renderer.world();
            bareWorld.instances.clear();
            bare.emplace(shaders, scene, std::move(bareWorld));
        }

        // Per view, its frames (the view and the frames of its camera motion): the reference,
        // the reference without trees (both cached), their tree mask, and the 1-spp frame
        // without trees that each policy's own frame is compared with.
        struct Frame {
            render::CameraView camera;
            image::LinearImage reference, referenceBare, bareOneSample;
            TreeMask mask;
        };
        std::vector<std::vector<Frame>> views;
        bool alphaMeaningful = false;
        for (const BenchView& v : sc.views) {
            std::vector<Frame> frames;
            for (const render::CameraView& camera : viewFrames(v, scene)) {
                Frame f;
                f.camera = camera;
                if (!withReference) {
                    frames.push_back(std::move(f));
                    continue;
                }
                const std::string key =
                    referenceKey(scene, camera, width, height, referenceSpp, info.renderer, sc.referenceLevel);
                f.reference = cache.get(key, [&] {
                    scene::LodSettings lod = scene.lod;
                    lod.level = sc.referenceLevel;
                    renderer.setLod(lod);
                    return supersampler.render(renderer, camera, width, height, referenceSpp);
                });
                f.referenceBare = cache.get(key + "; without trees", [&] {
                    return supersampler.render(*bare, camera, width, height, referenceSpp);
                });
                // As the cache stores them (half floats; idempotent on a cached image), so that
                // --no-cache measures the same and the model images below, rounded alike,
                // compare with them value for value.
                roundToHalf(f.reference);
                roundToHalf(f.referenceBare);
                f.bareOneSample = supersampler.render(*bare, camera, width, height, 1);
                f.mask = treeMask(f.reference, f.referenceBare);
                alphaMeaningful = alphaMeaningful || alphaVaries(f.reference);
                frames.push_back(std::move(f));
            }
            views.push_back(std::move(frames));
            step();
        }
        const std::string slug = fileSlug(sc.name);
        auto saveImage = [&](const std::string& what, const image::LinearImage& img) {
            if (o.imagesDir.empty()) return;
            std::error_code ec;
            std::filesystem::create_directories(o.imagesDir, ec);
            image::writeImage((o.imagesDir / (slug + "_" + what + ".png")).string(), img, {{"Software", "conifer bench"}});
        };
        if (!o.imagesDir.empty() && withReference) {
            const Frame& f = views.front().front();
            saveImage("reference", f.reference);
            image::LinearImage masked = f.reference;
            for (std::size_t i = 0; i < f.mask.covered.size(); ++i)
                if (!f.mask.covered[i])
                    for (int c = 0; c < 3; ++c) masked.rgba[i * 4 + c] *= 0.15f;
            saveImage("tree_mask", masked);
        }

        for (const Policy* p : scenarioPolicies(suite, sc)) {
            scene::LodSettings lod = policyLod(*p, scene, renderer.world(), views.front().front().camera, width, height);
            // The scenario's own limits where the policy sets none (lim3 is the scene's, above).
            if (sc.lim2World > 0 && p->lim2World == 0 && p->derivedLimitScale == 0) lod.lim2World = sc.lim2World;
            renderer.setLod(lod);
            renderer.setClusterCulling(p->clusterCulling);
            renderer.setCpuLod(p->cpuLod);
            Record r;
            r.scenario = sc.name;
            r.group = sc.group;
            r.policy = p->name;
            r.level = p->level;
            r.width = width;
            r.height = height;
            r.views = static_cast<int>(views.size());
            r.trees = renderer.world().instances.size();
            r.paperSeconds = sc.paperSeconds ? *sc.paperSeconds : NAN;
            r.referenceSpp = referenceSpp;
            r.referenceLevel = sc.referenceLevel;
            r.level0EstimateSeconds = level0.seconds;
            r.level0SkipReason = skipReason;
            if (!skipReason.empty() && p->level == "0") {
                // Not run: every measured field null, the record kept for the reason.
                for (double* x : {&r.frameMsMedian, &r.frameMsP95, &r.gpuMsMedian, &r.fragmentsMedian,
                                  &r.treesDrawnMean, &r.treeCoverage, &r.treeRmse, &r.treePsnrDb, &r.treeSsim,
                                  &r.treeSignalError, &r.alphaRmse, &r.imageRmse, &r.imagePsnrDb, &r.imageSsim,
                                  &r.maxAbs, &r.treesLevel4Mean, &r.submitMsMedian})
                    *x = NAN;
                for (double& x : r.treesPerLevelMean) x = NAN;
                r.lim1World = r.lim2World = NAN;
                for (std::size_t i = 0; i < views.size(); ++i) step();
                res.records.push_back(r);
                continue;
            }
            std::vector<double> frameMs, gpuMs, fragments, submitMs;
            double sumSquaredRmse = 0, sumSsim = 0, maxAbs = 0;
            TreeErrorSums tree, model, modelBlock;
            double flickerSum = 0, flickerReferenceSum = 0;
            std::size_t flickerPixels = 0;
            for (const std::vector<Frame>& frames : views) {
                const render::CameraView& camera = frames.front().camera;
                for (int i = 0; i < suite.warmupFrames; ++i) renderer.render(camera, target);
                glFinish();
                for (int i = 0; i < suite.timedFrames; ++i) {
                    const auto t0 = Clock::now();
                    renderer.render(camera, target);
                    glFinish();
                    frameMs.push_back(msSince(t0));
                    submitMs.push_back(renderer.stats().submitMs);
                    r.gpuDriven = renderer.stats().gpuLod;
                    if (renderer.stats().gpuMs >= 0) gpuMs.push_back(renderer.stats().gpuMs);
                    // The renderer counts each frame's fragment shader invocations itself.
                    if (renderer.stats().fragmentsShaded >= 0)
                        fragments.push_back(static_cast<double>(renderer.stats().fragmentsShaded));
                }
                const render::FrameStats& st = renderer.stats();
                r.treesDrawnMean += static_cast<double>(st.level == 0 ? r.trees : st.trees) / views.size();
                for (int l = 0; l < 4; ++l) r.treesPerLevelMean[l] += static_cast<double>(st.treesPerLevel[l]) / views.size();
                r.treesLevel4Mean += static_cast<double>(st.treesPerLevel[4]) / views.size();
                for (int l = 1; l < 5; ++l) r.lodDrawn = r.lodDrawn || st.treesPerLevel[l] > 0;
                r.lim1World = st.lim1World;
                r.lim2World = st.lim2World;
                r.treeGeometryBytes = static_cast<double>(st.treeGeometryBytes);
                r.treeInstanceBytes = static_cast<double>(st.instanceBytes);
                if (!withReference) {
                    // No reference to compare with: the timed frames only (and, with --images,
                    // the policy's frame to look at).
                    if (&frames == &views.front() && !o.imagesDir.empty())
                        saveImage(p->name, supersampler.render(renderer, camera, width, height, 1));
                    step();
                    continue;
                }
                // The policy's own image at one sample per pixel, as a frame of the viewer
                // would show it, against the level-0 many-sample reference: over the whole
                // frame, and on the tree pixels.
                image::LinearImage previous;
                for (std::size_t k = 0; k < frames.size(); ++k) {
                    const Frame& f = frames[k];
                    image::LinearImage img = supersampler.render(renderer, f.camera, width, height, 1);
                    if (k == 0 && &frames == &views.front()) saveImage(p->name, img);
                    if (k == 0) {
                        const image::DiffResult d = image::diffImages(img, f.reference, image::DiffThresholds{},
                                                                      p->name, "reference");
                        sumSquaredRmse += d.rmse * d.rmse;
                        sumSsim += d.ssim;
                        maxAbs = std::max(maxAbs, d.maxAbs);
                        tree += treeErrorSums(img, f.bareOneSample, f.reference, f.referenceBare, f.mask);
                        // The model error: the policy at the reference's samples (the same
                        // sub-pixel offsets), through half floats as the cached reference, so
                        // that the aliasing every 1-spp frame shares cancels.
                        // The reference's own level at its samples is the reference, value for
                        // value (measured: model RMSE 0): not rendered twice.
                        image::LinearImage supersampled;
                        if (p->level == sc.referenceLevel) {
                            supersampled = f.reference;
                        } else {
                            supersampled = supersampler.render(renderer, f.camera, width, height, referenceSpp);
                            roundToHalf(supersampled);
                        }
                        model += treeErrorSums(supersampled, f.referenceBare, f.reference, f.referenceBare, f.mask);
                        const image::LinearImage bareBlocks = blockAverage(f.referenceBare, kModelErrorBlock);
                        modelBlock += treeErrorSums(blockAverage(supersampled, kModelErrorBlock), bareBlocks,
                                                    blockAverage(f.reference, kModelErrorBlock), bareBlocks,
                                                    blockMask(f.mask, kModelErrorBlock));
                        if (k == 0 && &frames == &views.front()) saveImage(p->name + "_supersampled", supersampled);
                        r.treeCoverage += f.mask.fraction() / static_cast<double>(views.size());
                    } else {
                        // Flicker: the change from the frame before on the tree pixels of
                        // both, the policy's and the reference's over the same frames.
                        const TreeMask pair = maskUnion(frames[k - 1].mask, f.mask);
                        flickerSum += frameChangeSum(previous, img, pair);
                        flickerReferenceSum += frameChangeSum(frames[k - 1].reference, f.reference, pair);
                        flickerPixels += pair.count;
                        ++r.flickerPairs;
                    }
                    previous = std::move(img);
                }
                step();
            }
            const double n = static_cast<double>(views.size());
            r.frames = static_cast<int>(frameMs.size());
            r.frameMsMedian = median(frameMs);
            r.submitMsMedian = submitMs.empty() ? NAN : median(submitMs);
            r.frameMsP95 = percentile(frameMs, 95);
            r.gpuMsMedian = gpuMs.empty() ? NAN : median(gpuMs);
            r.gpuMsNullReason = gpuTimeNullReason(info.renderer, r.gpuMsMedian, r.frameMsMedian);
            if (!r.gpuMsNullReason.empty()) r.gpuMsMedian = NAN;
            r.fragmentsMedian = fragments.empty() ? NAN : median(fragments);
            if (!withReference) {
                for (double* x : {&r.treeCoverage, &r.treeRmse, &r.treePsnrDb, &r.treeSsim, &r.treeSignalError,
                                  &r.alphaRmse, &r.imageRmse, &r.imagePsnrDb, &r.imageSsim, &r.maxAbs})
                    *x = NAN;
                res.records.push_back(r);
                continue;
            }
            r.imageRmse = std::sqrt(sumSquaredRmse / n);
            // PSNR of the pooled RMSE (image/image_diff.hpp's definition, peak 1 in linear
            // radiance); +inf for identical images becomes null in JSON.
            r.imagePsnrDb = r.imageRmse > 0 ? 20.0 * std::log10(1.0 / r.imageRmse) : INFINITY;
            r.imageSsim = sumSsim / n;
            r.maxAbs = maxAbs;
            r.treeRmse = tree.rmse();
            r.treePsnrDb = tree.psnrDb();
            r.treeSsim = tree.meanSsim();
            r.treeSignalError = tree.signalError();
            r.treeModelRmse = model.rmse();
            r.treeModelPsnrDb = model.psnrDb();
            r.treeModelSignalError = model.signalError();
            r.treeModelRmseBlock = modelBlock.rmse();
            if (alphaMeaningful) {
                r.alphaRmse = tree.alphaRmse();
            } else {
                r.alphaRmse = NAN;
                r.alphaNullReason = "the reference is opaque at every pixel (the sky writes alpha 1): no coverage "
                                    "to compare in alpha";
            }
            if (flickerPixels > 0) {
                r.flicker = flickerSum / static_cast<double>(flickerPixels);
                r.flickerReference = flickerReferenceSum / static_cast<double>(flickerPixels);
                r.flickerExcess = r.flicker - r.flickerReference;
            }
            res.records.push_back(r);
        }
        if (o.warn)
            for (const std::string& e : context->takeErrors()) o.warn(sc.name + ": GL: " + e);
    }
    computeLevel0Ratios(res.records);
    res.settings.referencesCached = cache.hits();
    res.settings.referencesRendered = cache.misses();
    res.settings.wallSeconds = msSince(wallStart) / 1000.0;
    return res;
}

} // namespace conifer::bench
