#include "render/frame_renderer.hpp"

#include "core/error.hpp"

#include "render/frame_uniforms.hpp"
#include "render/lod.hpp"
#include "render/lod_clusters.hpp"
#include "render/environment_uniforms.hpp"
#include "render/lod_pass.hpp"
#include "render/shadow_pass.hpp"
#include "render/sky_occlusion.hpp"
#include "render/terrain_pass.hpp"
#include "render/tree_pass.hpp"

#include <chrono>
#include <cstdio>
#include <glm/gtc/matrix_inverse.hpp>

namespace conifer::render {

CameraView sceneCamera(const scene::Scene& scene) {
    return {scene.camera.eye, scene.camera.target, static_cast<float>(scene.camera.fovDegrees),
            static_cast<float>(scene.camera.nearWorld), static_cast<float>(scene.camera.farWorld)};
}

FrameRenderer::FrameRenderer(const gl::ShaderLibrary& shaders, const scene::Scene& scene)
    : FrameRenderer(shaders, scene, world::buildWorld(scene)) {}

FrameRenderer::FrameRenderer(const gl::ShaderLibrary& shaders, const scene::Scene& scene, world::World world)
    : scene_(scene), world_(std::move(world)), frameUniforms_(gl::dynamicBuffer(sizeof(FrameUniforms))),
      layerUniforms_(gl::dynamicBuffer(sizeof(FrameUniforms))),
      environmentUniforms_(gl::dynamicBuffer(sizeof(EnvironmentUniforms))),
      emptyVao_(gl::VertexArray::create()),
      shaders_(shaders), timerStart_(gl::TimestampQuery::create()), timerEnd_(gl::TimestampQuery::create()),
      fragments_(gl::FragmentQuery::create()) {
    variant_ = sceneVariant(scene_, kMaxSuns);
    buildPasses();
    // Level 0 until setLod(): callers that predate the levels (conifer view, tests/render)
    // keep the explicit-needle reference; `conifer render` applies the scene's lod.
    scene::LodSettings lod = scene.lod;
    lod.level.assign(1, '0'); // not = "0": GCC 12 false -Wrestrict (GCC bug 105329)
    setLod(lod);
    visible_.reserve(world_.instances.size());
    draws_.reserve(2 * world_.instances.size());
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

void FrameRenderer::buildPasses() {
    skyProgram_ = shaders_.program({"fullscreen.vert", "sky.frag"}, variant_.defines());
    terrainPass_ = std::make_unique<TerrainPass>(shaders_, world_.terrain, variant_);
    treePass_ = std::make_unique<TreePass>(shaders_, world_, variant_);
    shadowPass_.reset();
    // The sky grids do not depend on the variant: built once, kept while the scene asks.
    if (!variant_.skyOcclusion) skyOcclusion_.reset();
    else if (!skyOcclusion_) skyOcclusion_ = std::make_unique<SkyOcclusion>(shaders_, world_, tableCache_, tableCache_.dir());
    if (variant_.shadows) shadowPass_ = std::make_unique<ShadowPass>(shaders_, world_, lod_.twigSelfShadowing, tableCache_);
}

void FrameRenderer::ensureVariant() {
    const PassVariant want = sceneVariant(scene_, kMaxSuns);
    if (want == variant_) return;
    variant_ = want;
    buildPasses();
    lodPass_.reset();
    if (level_ != 0) ensureLodPass();
    if (shadowPass_) shadowPass_->prepare(lod_);
}

void FrameRenderer::render(const CameraView& camera, RenderTarget& target, glm::vec2 jitter) {
    const auto start = std::chrono::steady_clock::now();
    if (target.width() == 0 || target.height() == 0) return; // minimised: nothing to draw
    ensureVariant();
    const CameraMatrices m = cameraMatrices(camera, target.width(), target.height(), jitter);

    // GPU time from timestamps around the frame (GL_TIMESTAMP; llvmpipe's
    // GL_TIME_ELAPSED reads garbage here), the sun maps included when they are rendered.
    glQueryCounter(timerStart_.id(), GL_TIMESTAMP);
    const bool countFragments = GLAD_GL_ARB_pipeline_statistics_query;
    if (countFragments) glBeginQuery(GL_FRAGMENT_SHADER_INVOCATIONS_ARB, fragments_.id());

    // Shadows and atmosphere: only for the variants that read them.
    stats_.shadowMapsRendered = 0;
    if (variant_.shadows || variant_.atmosphere) {
        EnvironmentUniforms env{};
        if (shadowPass_) {
            shadowPass_->update(scene_.lights, lod_, env);
            shadowPass_->bind();
            stats_.shadowMapsRendered = static_cast<std::size_t>(shadowPass_->mapsRendered());
        }
        const scene::Atmosphere& a = scene_.atmosphere;
        env.atmosphereColor = glm::vec4(a.color, a.enabled ? static_cast<float>(a.densityPerWorld) : 0.0f);
        env.atmosphereParams = glm::vec4(static_cast<float>(a.heightFalloffPerWorld), 0, 0, 0);
        glNamedBufferSubData(environmentUniforms_.id(), 0, sizeof env, &env);
        glBindBufferBase(GL_UNIFORM_BUFFER, kEnvironmentUniformBinding, environmentUniforms_.id());
    }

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
    if (skyOcclusion_) skyOcclusion_->bind();
    target.bindForDrawing();
    glDisable(GL_BLEND);
    glDisable(GL_CULL_FACE);
    glDepthMask(GL_TRUE);
    glClipControl(GL_LOWER_LEFT, GL_ZERO_TO_ONE); // reversed Z (render/camera.hpp)
    glClearDepth(0.0);
    glClear(GL_DEPTH_BUFFER_BIT);
    stats_.drawCalls = 0;

    // The opaque terrain first, then the sky only where the terrain left the far plane
    // (depth still the cleared 0): the early depth test keeps the sky's fragments off the
    // ground, about 0.6 of a fragment a pixel on a forest view. Both have alpha 1, so every
    // pixel has an opaque background before the trees blend over it.
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_GREATER);
    terrainPass_->draw();
    ++stats_.drawCalls;

    glDepthFunc(GL_GEQUAL); // the sky's triangle lies at depth 0, the far plane
    glDepthMask(GL_FALSE);
    glUseProgram(skyProgram_.id());
    glBindVertexArray(emptyVao_.id());
    glDrawArrays(GL_TRIANGLES, 0, 3);
    ++stats_.drawCalls;
    glDepthMask(GL_TRUE);
    glDepthFunc(GL_GREATER);

    // Trees after the terrain, same depth test; needles are closed cylinders, so no culling
    // is needed (and none is on: thin geometry of either winding must show).
    stats_.level = level_;
    // The tree layer only where level 4 may be drawn through it (made once per target size).
    // At a reduced crown resolution the layer is used in any mode, at its own size, with the
    // frame uniforms of its viewport (the pixel angle the level-4 proxies and marches use).
    const bool reducedCrowns = crownResolution_ < 1.0;
    treeLayer_ = wholeTreesNeeded() && (lod_.crownOcclusion != "off" || reducedCrowns)
                     ? target.treeLayer(crownResolution_)
                     : TreeLayerTarget{};
    if (treeLayer_.reduced()) {
        FrameUniforms layerU = u;
        layerU.viewport = {static_cast<float>(treeLayer_.layerWidth), static_cast<float>(treeLayer_.layerHeight),
                           2.0f * m.tanHalfFov / static_cast<float>(treeLayer_.layerHeight), m.tanHalfFov};
        glNamedBufferSubData(layerUniforms_.id(), 0, sizeof layerU, &layerU);
        treeLayer_.frameUniforms = frameUniforms_.id();
        treeLayer_.layerUniforms = layerUniforms_.id();
    }
    stats_.crownResolution = treeLayer_.reduced() ? crownResolution_ : 1.0;
    if (!drawTrees_) { // the view's background: terrain and sky only (setDrawTrees)
        stats_.gpuLod = false;
        for (auto& n : stats_.treesPerLevel) n = 0;
        stats_.treesCulled = stats_.treesFading = stats_.proxiesDrawn = stats_.treeDrawCalls = 0;
        stats_.treesCrossing = stats_.clustersTested = stats_.clustersCulled = stats_.proxiesCulled = 0;
    } else if (level_ == 0) {
        treePass_->draw();
        stats_.gpuLod = false;
        for (auto& n : stats_.treesPerLevel) n = 0;
        stats_.treesCulled = stats_.treesFading = stats_.proxiesDrawn = 0;
        stats_.treesCrossing = stats_.clustersTested = stats_.clustersCulled = stats_.proxiesCulled = 0;
        stats_.treesPerLevel[0] = world_.instances.size();
        stats_.treeDrawCalls = static_cast<std::size_t>(treePass_->stats().drawCalls);
    } else {
        drawTreesLod(camera, m.viewProjection, m.pixelAngle);
    }
    stats_.drawCalls += stats_.treeDrawCalls;
    stats_.submitMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    if (drawTrees_ && level_ != 0 && stats_.gpuLod) collectGpuStats();
    stats_.treeMarches = stats_.treeMarchesCulled = -1;
    if (countMarches_ && level_ != 0 && lodPass_) {
        const TreeMarchCounts c = lodPass_->readMarchCounts();
        stats_.treeMarches = static_cast<long long>(c.marched);
        stats_.treeMarchesCulled = static_cast<long long>(c.culled);
    }

    if (countFragments) glEndQuery(GL_FRAGMENT_SHADER_INVOCATIONS_ARB);
    glQueryCounter(timerEnd_.id(), GL_TIMESTAMP);
    GLuint64 t0 = 0, t1 = 0;
    glGetQueryObjectui64v(timerStart_.id(), GL_QUERY_RESULT, &t0);
    glGetQueryObjectui64v(timerEnd_.id(), GL_QUERY_RESULT, &t1);
    stats_.gpuMs = t1 >= t0 ? static_cast<double>(t1 - t0) * 1e-6 : -1.0;
    stats_.fragmentsShaded = -1;
    if (countFragments) {
        GLuint64 n = 0;
        glGetQueryObjectui64v(fragments_.id(), GL_QUERY_RESULT, &n);
        stats_.fragmentsShaded = static_cast<long long>(n);
    }
    stats_.cpuMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

void FrameRenderer::setLod(const scene::LodSettings& lod) {
    level_ = parseLodLevel(lod.level, "lod.level");
    const CrownOcclusion crownOcclusion = parseCrownOcclusion(lod.crownOcclusion, "lod.crown_occlusion");
    checkCrownResolution(lod.crownResolution, "lod.crown_resolution");
    lod_ = lod;
    crownResolution_ = lod.crownResolution;
    // A different level-3 shader variant: the level passes are rebuilt (the sun's view too).
    if (lodPass_ && lodPass_->twigSelfShadowing() != lod.twigSelfShadowing) {
        lodPass_.reset();
        if (shadowPass_) shadowPass_ = std::make_unique<ShadowPass>(shaders_, world_, lod.twigSelfShadowing, tableCache_);
    }
    // Level 4's tables are built only where level 4 may be drawn (auto, or forced).
    if (lodPass_ && wholeTreesNeeded() && !lodPass_->hasTreeVolumes()) lodPass_.reset();
    // Level 1's needle strips likewise, only where level 1 may be drawn (auto, or forced).
    if (lodPass_ && needleStripsNeeded() && !lodPass_->hasNeedleStrips()) lodPass_.reset();
    // The level passes' per-prototype tables are built here, once, not inside a frame (the
    // sun's view too).
    if (level_ != 0) ensureLodPass();
    (void)crownOcclusion;
    if (lodPass_) lodPass_->setCrownOcclusion(layerCrownOcclusion());
    if (lodPass_) lodPass_->setFootprintMarch(lod.footprintMarch);
    if (lodPass_) lodPass_->setSplatSubPixel(lod.splatSubPixel);
    if (shadowPass_) shadowPass_->prepare(lod_);
}

void FrameRenderer::checkCrownResolution(double fraction, const std::string& key) {
    if (!(fraction >= scene::kMinCrownResolution && fraction <= 1.0)) {
        char text[160];
        std::snprintf(text, sizeof text, "must be in [%g, 1] (a fraction of the frame's resolution per axis), got %g",
                      scene::kMinCrownResolution, fraction);
        throw InputError(key, text);
    }
}

void FrameRenderer::setCrownResolution(double fraction) {
    checkCrownResolution(fraction, "crown resolution");
    crownResolution_ = fraction;
    if (lodPass_) lodPass_->setCrownOcclusion(layerCrownOcclusion());
}

// The scene's mode, "layer" where it is "off" but the crowns are drawn at a reduced resolution
// (they go through the layer then).
CrownOcclusion FrameRenderer::layerCrownOcclusion() const {
    const CrownOcclusion mode = parseCrownOcclusion(lod_.crownOcclusion, "lod.crown_occlusion");
    return mode == CrownOcclusion::Off && crownResolution_ < 1.0 ? CrownOcclusion::Layer : mode;
}

void FrameRenderer::ensureLodPass() {
    if (lodPass_) return;
    const auto start = std::chrono::steady_clock::now();
    lodPass_ = std::make_unique<LodPass>(shaders_, world_, lod_.twigSelfShadowing, tableCache_, variant_,
                                         wholeTreesNeeded(), needleStripsNeeded());
    glFinish(); // the cone tables' compute dispatches and the uploads are part of the start-up
    lodPassBuildMs_ += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    lodPass_->setExactOrder(exactOrder_);
    lodPass_->setClusterCulling(clusterCulling_);
    lodPass_->setCrownOcclusion(layerCrownOcclusion());
    lodPass_->setCountMarches(countMarches_);
    lodPass_->setFootprintMarch(lod_.footprintMarch);
    lodPass_->setSplatSubPixel(lod_.splatSubPixel);
    if (lodPass_->hasGpuLod()) lodPass_->gpuLod().setWaitForCounts(waitForLodCounts_);
    stats_.lodInstanceBytes = static_cast<std::size_t>(lodPass_->instanceBytes() / std::max<std::int64_t>(1, static_cast<std::int64_t>(world_.instances.size())));
    stats_.lodFrameBytes = stats_.lodPrototypeBytes = 0;
    stats_.lodGeometryBytes = static_cast<std::size_t>(lodPass_->geometryBytes());
    stats_.lodVolumeAtlasBytes =
        lodPass_->hasTreeVolumes() ? static_cast<std::size_t>(lodPass_->treeVolumes().atlasBytes()) : 0;
    if (lodPass_->hasGpuLod()) {
        const GpuLod& g = lodPass_->gpuLod();
        stats_.lodInstanceBytes += static_cast<std::size_t>(g.residentBytes() / std::max<std::int64_t>(1, static_cast<std::int64_t>(world_.instances.size())));
        stats_.lodFrameBytes = static_cast<std::size_t>(g.frameBytes());
        // Its per-frame constants, the level programs' constants (lod/lod_prototype.glsl) and
        // level 4's (lod/tree_volume.glsl), resident; not the tables (geometry bytes).
        stats_.lodPrototypeBytes = static_cast<std::size_t>(g.prototypeBytes()) + sizeof(LodPrototypeShadingGpu) +
                                   (lodPass_->hasTreeVolumes() ? sizeof(TreeVolumeRecordGpu) : 0);
    }
}

void FrameRenderer::setWaitForLodCounts(bool wait) {
    waitForLodCounts_ = wait;
    if (lodPass_ && lodPass_->hasGpuLod()) lodPass_->gpuLod().setWaitForCounts(wait);
}

void FrameRenderer::setLimitStats(float pixelAngle) {
    if (!world_.prototypes.empty()) {
        const LodLimits lim = resolveLodLimits(lod_, world_.prototypes[0].model, pixelAngle);
        stats_.lim1World = lim.lim1World * lodScale_;
        stats_.lim2World = lim.lim2World * lodScale_;
        stats_.lim3World = lim.lim3World * lodScale_;
    }
    stats_.lodScale = lodScale_;
}

void FrameRenderer::drawTreesGpu(const glm::mat4& viewProjection, float pixelAngle) {
    GpuLodFrame f;
    f.frustum = frustumOf(viewProjection);
    f.forcedLevel = level_ > 0 ? level_ : 0;
    f.lod = &lod_;
    f.lodScale = lodScale_;
    f.pixelAngle = pixelAngle;
    f.clusterCulling = clusterCulling_;
    // Front to back only into a layer (the records' order and the commands follow this flag).
    f.volumesFrontToBack = lodPass_->crownOcclusion() != CrownOcclusion::Off && treeLayer_.layerFramebuffer != 0;
    f.layer = treeLayer_;
    lodPass_->drawGpu(f);
    setLimitStats(pixelAngle);
    stats_.gpuLod = true;
    stats_.treeDrawCalls = static_cast<std::size_t>(lodPass_->frameStats().drawCalls);
}

// The proxies the level pass drew this frame, as the stats name them (both paths).
void FrameRenderer::copyProxyCounts(const LodPassFrameStats& f) {
    stats_.needleStrips = static_cast<std::size_t>(f.needleStrips);
    stats_.conePoints = static_cast<std::size_t>(f.conePoints);
    stats_.conesResolved = static_cast<std::size_t>(f.conesResolved);
    stats_.twigStrips = static_cast<std::size_t>(f.twigStrips);
    stats_.woodStrips = static_cast<std::size_t>(f.woodStrips);
    stats_.treeVolumes = static_cast<std::size_t>(f.treeVolumes);
    stats_.treeSplats = static_cast<std::size_t>(f.treeSplats);
    stats_.proxiesDrawn = stats_.needleStrips + stats_.conePoints + stats_.twigStrips + stats_.woodStrips + stats_.treeVolumes;
}

void FrameRenderer::collectGpuStats() {
    lodPass_->collectGpuStats();
    const GpuLodCounts& c = lodPass_->gpuLod().counts();
    stats_.lodCountsLag = c.valid && !waitForLodCounts_ ? GpuLod::kCounterFrames - 1 : 0;
    for (int l = 0; l < 5; ++l) stats_.treesPerLevel[l] = c.treesPerLevel[static_cast<std::size_t>(l)];
    stats_.treesFading = c.fading;
    stats_.treesCulled = c.culled;
    stats_.treesCrossing = c.crossing;
    stats_.clustersTested = stats_.clustersCulled = stats_.proxiesCulled = 0;
    copyProxyCounts(lodPass_->frameStats());
    stats_.trees = c.valid ? world_.instances.size() - c.culled : 0;
    stats_.needlesDrawn = 0;
    stats_.segmentsDrawn = 0;
    stats_.treeTriangles = 2 * (stats_.needleStrips + stats_.twigStrips + stats_.woodStrips);
}

void FrameRenderer::setCountMarches(bool on) {
    countMarches_ = on;
    if (lodPass_) lodPass_->setCountMarches(on);
}

void FrameRenderer::setClusterCulling(bool on) {
    clusterCulling_ = on;
    if (lodPass_) lodPass_->setClusterCulling(on);
}

void FrameRenderer::setLodScale(double scale) {
    if (!(scale > 0 && scale <= 1)) throw InputError("lod scale", "must be in (0, 1], got " + std::to_string(scale));
    lodScale_ = scale;
}

void FrameRenderer::setExactOrder(bool exact) {
    exactOrder_ = exact;
    if (lodPass_) lodPass_->setExactOrder(exact);
}

void FrameRenderer::drawTreesLod(const CameraView& camera, const glm::mat4& viewProjection, float pixelAngle) {
    ensureLodPass();
    const bool gpu = lodPath_ != LodPath::Cpu;
    if (gpu && !exactOrder_ && lodPass_->hasGpuLod()) {
        drawTreesGpu(viewProjection, pixelAngle);
        return;
    }
    stats_.gpuLod = false;
    stats_.lodCountsLag = 0;
    const Frustum frustum = frustumOf(viewProjection);
    for (auto& n : stats_.treesPerLevel) n = 0;
    stats_.treesCulled = stats_.treesFading = stats_.treesCrossing = 0;
    visible_.clear();
    for (std::uint32_t i = 0; i < world_.instances.size(); ++i) {
        const forest::TreeInstance& t = world_.instances[i];
        const forest::TreeModel& model = world_.prototypes[t.prototype].model;
        const glm::vec3 centre = treePointToWorld(t, glm::vec3(model.sphereCentre));
        const float radius = t.scale * static_cast<float>(model.sphereRadiusWorld);
        const float distance = glm::length(centre - camera.eye);
        // Grown by the proxies' reach past the geometry (strips widened to a pixel).
        const float reach = radius + proxyPaddingWorld(distance, radius, pixelAngle);
        if (!sphereInFrustum(frustum, centre, reach)) {
            ++stats_.treesCulled;
            continue;
        }
        visible_.push_back({distance, i, !sphereInsideFrustum(frustum, centre, reach)});
    }
    // Back to front between trees (farthest first); within a tree, the prototype's bucket order.
    std::sort(visible_.begin(), visible_.end(), [](const TreeKey& a, const TreeKey& b) {
        return a.distance != b.distance ? a.distance > b.distance : a.instance < b.instance;
    });
    draws_.clear();
    // The limits of each prototype once a frame: resolveLodLimits walks every twig of the
    // prototype (the Scots pine's 21 000), which per tree was ~10 % of the forest view's frame.
    prototypeLimits_.clear();
    for (const world::Prototype& p : world_.prototypes)
        prototypeLimits_.push_back(resolveLodLimits(lod_, p.model, pixelAngle));
    for (const TreeKey& k : visible_) {
        const forest::TreeInstance& t = world_.instances[k.instance];
        if (k.crossesFrustum) ++stats_.treesCrossing;
        if (level_ > 0) {
            draws_.push_back({k.instance, level_, 1.0f, true, k.crossesFrustum});
            ++stats_.treesPerLevel[level_];
            continue;
        }
        // The limits scale with the tree: its needles, cones and twigs are scaled alike.
        // (lodScale_: the frame budget's factor, 1 at full quality.)
        const LodLimits lim = treeLodLimits(prototypeLimits_[t.prototype], lod_, t.scale, lodScale_);
        const LodChoice choice = chooseLevel(k.distance, lim, lod_.fadeBand);
        ++stats_.treesPerLevel[choice.nearLevel];
        if (choice.weightFar > 0 && choice.farLevel != choice.nearLevel) {
            ++stats_.treesFading;
            draws_.push_back({k.instance, choice.farLevel, choice.weightFar, true, k.crossesFrustum});
            // Level 4's volume holds its own wood: the nearer level draws its wood faded.
            const bool nearWood = choice.farLevel == 4;
            draws_.push_back({k.instance, choice.nearLevel, 1.0f - choice.weightFar, nearWood, k.crossesFrustum,
                              nearWood ? 1.0f - choice.weightFar : 1.0f});
        } else {
            draws_.push_back({k.instance, choice.nearLevel, 1.0f, true, k.crossesFrustum});
        }
    }
    setLimitStats(pixelAngle);
    lodPass_->draw(draws_, camera.eye, frustum, pixelAngle, &treeLayer_);
    const LodPassFrameStats& f = lodPass_->frameStats();
    stats_.clustersTested = static_cast<std::size_t>(f.clustersTested);
    stats_.clustersCulled = static_cast<std::size_t>(f.clustersCulled);
    stats_.proxiesCulled = static_cast<std::size_t>(f.proxiesCulled);
    copyProxyCounts(f);
    stats_.treeDrawCalls = static_cast<std::size_t>(f.drawCalls);
    stats_.trees = visible_.size();
    stats_.needlesDrawn = 0;
    stats_.segmentsDrawn = 0;
    stats_.treeTriangles = 2 * (stats_.needleStrips + stats_.twigStrips + stats_.woodStrips);
}

} // namespace conifer::render
