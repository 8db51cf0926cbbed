#include "render/lod_pass.hpp"

#include "core/error.hpp"
#include "forest/twig_light_table.hpp"
#include "render/frame_uniforms.hpp"
#include "render/lod.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>
#include <glm/geometric.hpp>

namespace conifer::render {

std::vector<ConeGpu> needleCones(const forest::TreeModel& tree) {
    std::vector<ConeGpu> out;
    for (const forest::TwigPlacement& t : tree.twigs) {
        const double dh = forest::twigConeSpacingWorld(tree.cone, t);
        for (int k = 0; k < t.coneCount; ++k) {
            // Cone k's apex at (k + 1/2) dh along the twig (forest/twig.hpp).
            const glm::dvec3 apex = t.base + t.axis * ((k + 0.5) * dh);
            // w: the twig's cone count and spacing, for the twig overlap (lod_overlap.glsl).
            out.push_back({glm::vec4(glm::vec3(apex), static_cast<float>(t.coneCount)),
                           glm::vec4(glm::vec3(t.axis), static_cast<float>(dh))});
        }
    }
    return out;
}

std::vector<TwigGpu> twigCylinders(const forest::TreeModel& tree) {
    std::vector<TwigGpu> out;
    for (const forest::TwigPlacement& t : tree.twigs) {
        if (t.coneCount <= 0) continue;
        const double dh = forest::twigConeSpacingWorld(tree.cone, t);
        out.push_back({glm::vec4(glm::vec3(t.base), static_cast<float>(t.coneCount * dh)),
                       glm::vec4(glm::vec3(t.axis), static_cast<float>(dh))});
    }
    return out;
}

namespace {

// A kind's items of every prototype, gathered at start-up (LodPass::KindBuffers).
template <class T> struct KindStaging {
    std::vector<T> items;
    std::vector<std::uint32_t> orders, clusters;
};

// Appends one prototype's items of a kind, their clusters, and its back-to-front orders for
// every bucket direction (of the merged item indices).
template <class T, class Kind>
void buildKind(const std::vector<T>& items, std::vector<glm::vec3> keyPoints, const std::vector<std::uint32_t>& clusters,
               std::uint32_t clusterCount, KindStaging<T>& staging, Kind& kind) {
    kind.first = static_cast<GLint>(staging.items.size());
    kind.orderFirst = static_cast<GLint>(staging.orders.size());
    kind.count = static_cast<GLint>(items.size());
    staging.items.insert(staging.items.end(), items.begin(), items.end());
    staging.clusters.insert(staging.clusters.end(), clusters.begin(), clusters.end());
    kind.perCluster.assign(clusterCount, 0);
    for (std::uint32_t c : clusters) ++kind.perCluster[c];
    // The 26 sorts (linear-time counting sorts, render/lod.hpp) are independent: one per
    // hardware thread at a time. Each thread writes its own bucket's slice, so the result is
    // the sequential one.
    std::vector<std::uint32_t> orders(items.size() * kOrderBuckets);
    std::atomic<int> next{0};
    const auto work = [&] {
        for (int b = next++; b < kOrderBuckets; b = next++)
            backToFrontOrder(keyPoints, orderBucketDirections()[static_cast<std::size_t>(b)],
                             orders.data() + items.size() * static_cast<std::size_t>(b));
    };
    const unsigned threads = items.size() < 4096 ? 1u : std::clamp(std::thread::hardware_concurrency(), 1u, 16u);
    std::vector<std::thread> pool;
    for (unsigned t = 1; t < threads; ++t) pool.emplace_back(work);
    work();
    for (std::thread& t : pool) t.join();
    for (std::uint32_t& o : orders) o += static_cast<std::uint32_t>(kind.first);
    staging.orders.insert(staging.orders.end(), orders.begin(), orders.end());
    kind.keyPoints = std::move(keyPoints);
}

// Tree-space direction of world direction d under the instance's rotation about +Y
// (the inverse of treeDirToWorld in glsl/tree/tree_instances.glsl).
glm::vec3 worldDirToTree(const forest::TreeInstance& t, glm::vec3 d) {
    const float c = std::cos(t.rotationY), s = std::sin(t.rotationY);
    return {c * d.x - s * d.z, d.y, s * d.x + c * d.z};
}

} // namespace

LodPass::LodPass(const gl::ShaderLibrary& shaders, const world::World& world, bool twigSelfShadowing,
                 NeedleTableCache& tableCache, const PassVariant& variant, bool wholeTrees, bool needleStrips)
    : world_(world), twigSelfShadowing_(twigSelfShadowing), variant_(variant) {
    needleStrips_ = needleStrips;
    bool specular = false;
    for (const world::Prototype& p : world.prototypes)
        specular = specular || glm::length(p.needle.specular) > 0 || glm::length(p.bark.specular) > 0;
    // Shader variants: a scene without specular materials skips the R_s evaluations.
    const std::string spec = specular ? "1" : "0";
    const std::string selfShadowing = twigSelfShadowing ? "1" : "0";
    // How the vertex stages find their draw record (lod/lod_items.glsl).
    const std::map<std::string, std::string> items = lodItemDefines();
    auto withItems = [&](std::map<std::string, std::string> d) {
        d.insert(items.begin(), items.end());
        d.emplace("LOD_PROTOTYPES", "1"); // the constants from the prototype's record (lod/lod_prototype.glsl)
        return variant.defines(d);
    };
    needleProgram_ = LodProgram(shaders.program({"lod/strip.vert", "lod/needle_strip.frag"},
                                                withItems({{"ITEM_KIND", "0"}, {"LOD_SPECULAR", spec}})));
    woodProgram_ = LodProgram(shaders.program({"lod/strip.vert", "lod/needle_strip.frag"},
                                              withItems({{"ITEM_KIND", "1"}, {"LOD_SPECULAR", spec}})));
    twigProgram_ = LodProgram(shaders.program(
        {"lod/strip.vert", "lod/twig_strip.frag"},
        withItems({{"ITEM_KIND", "2"}, {"LOD_SPECULAR", spec}, {"TWIG_SELF_SHADOWING", selfShadowing}})));
    // Cone halves with 4-point rules per piece: half the cost of 8 on llvmpipe (docs/lod.md).
    coneProgram_ = LodProgram(shaders.program({"lod/cone_point.vert", "lod/cone_point.frag"},
                                              withItems({{"LOD_SPECULAR", spec}, {"CONE_NODES", "4"}})));
    coneResolvedProgram_ = LodProgram(shaders.program({"lod/cone_resolved.vert", "lod/cone_resolved.frag"},
                                                      withItems({{"LOD_SPECULAR", spec}})));
    // The needle strips draw every needle; the wood program's pass is set per pass in draw().
    glProgramUniform1i(needleProgram_.program.id(), needleProgram_.woodPass, 0);
    emptyVao_ = gl::VertexArray::create();
    // The cone halves' light, tabulated once per prototype from the exact 8-point quadratures.
    const gl::Program coneTableProgram = shaders.program({"lod/cone_table.comp"}, {{"CONE_NODES", "8"}});

    std::size_t maxItems = 1;
    KindStaging<NeedleGpu> needles;
    KindStaging<SegmentGpu> wood;
    KindStaging<ConeGpu> cones;
    KindStaging<TwigGpu> twigs;
    std::vector<LodPrototypeShadingGpu> shading;
    std::vector<float> twigLight;
    std::vector<glm::vec4> clusterSpheres;
    // The cone halves' tables, one per prototype in turn (lod/cone_table.comp writes each).
    coneTables_ = gl::Buffer::create();
    const GLsizeiptr coneTableBytes = static_cast<GLsizeiptr>(kConeTableCells * sizeof(glm::vec4));
    glNamedBufferStorage(coneTables_.id(), std::max<GLsizeiptr>(1, static_cast<GLsizeiptr>(world.prototypes.size())) * coneTableBytes,
                         nullptr, 0);
    geometryBytes_ += static_cast<std::int64_t>(world.prototypes.size()) * coneTableBytes;
    for (const world::Prototype& src : world.prototypes) {
        const forest::TreeModel& m = src.model;
        const std::size_t index = prototypes_.size();
        PrototypeGpu p;
        LodPrototypeShadingGpu s;
        const forest::NeedleParams& np = m.cone.params;
        s.needles = glm::vec4(static_cast<float>(np.needlesPerCone), static_cast<float>(np.needleRadiusWorld),
                              static_cast<float>(np.needleLengthWorld), static_cast<float>(np.needleAngleRad));
        s.shape.z = static_cast<float>(m.cone.rimRadiusWorld);
        // 512 x 4 and 128 rows x 2 rolls (render/table_cache.cpp): the one-twig test needs both
        // (64 x 1 gave +29 % at level 3). Cached on disk, shared by prototypes of equal needles.
        const NeedleTables& tables = tableCache.get(np);
        p.coneUnion = tables.coneUnion;
        p.twigOverlap = tables.twigOverlap;
        s.coneUnion = tables.coneUnion;
        s.twigOverlap = tables.twigOverlap;
        // Level 1's strip overlap (render::stripOverlapTable) for a twig of this prototype's
        // mean cone count and spacing; a tree without twigs has no needle strips to scale.
        s.stripOverlap.fill(1.0f);
        if (!m.twigs.empty()) {
            double coneCount = 0, dh = 0;
            for (const forest::TwigPlacement& t : m.twigs) {
                coneCount += t.coneCount;
                dh += forest::twigConeSpacingWorld(m.cone, t);
            }
            const double n = static_cast<double>(m.twigs.size());
            s.stripOverlap = tableCache.stripOverlap(np, static_cast<int>(std::lround(coneCount / n)), dh / n);
        }
        s.needleDiffuse = glm::vec4(src.needle.diffuse, src.needle.shininess);
        s.needleSpecular = glm::vec4(src.needle.specular, 0.0f);
        s.barkDiffuse = glm::vec4(src.bark.diffuse, src.bark.shininess);
        s.barkSpecular = glm::vec4(src.bark.specular, 0.0f);
        s.barkUpperDiffuse = glm::vec4(src.barkUpperDiffuse, 0.0f);
        s.shape.x = src.barkBandTree.x;
        s.shape.y = src.barkBandTree.y;
        s.bases.y = static_cast<std::uint32_t>(index * kConeTableCells);
        glProgramUniform1f(coneTableProgram.id(), glGetUniformLocation(coneTableProgram.id(), "uPhi"), s.needles.w);
        glProgramUniform1f(coneTableProgram.id(), glGetUniformLocation(coneTableProgram.id(), "uShininess"), src.needle.shininess);
        // Levels 2 and 3's crown overlap (render/crown_overlap.hpp), cached on disk per prototype,
        // in the prototype's record (lod/lod_prototype.glsl: crownCones, crownTwigs).
        p.crownOverlap.cones.fill(1.0f);
        p.crownOverlap.twigs.fill(1.0f);
        if (!m.twigs.empty()) p.crownOverlap = tableCache.crownOverlap({&m, p.coneUnion, p.twigOverlap});
        s.crownCones = p.crownOverlap.cones;
        s.crownTwigs = p.crownOverlap.twigs;
        glUseProgram(coneTableProgram.id());
        glBindBufferRange(GL_SHADER_STORAGE_BUFFER, kConeTableBinding, coneTables_.id(),
                          static_cast<GLintptr>(index) * coneTableBytes, coneTableBytes);
        glDispatchCompute((kConeTableCells + 63) / 64, 1, 1);
        // Level 3's light: which needles of this prototype's twigs the eye sees, ray cast once
        // from its explicit needles over the cone spacings its twigs use (docs/twig.md).
        {
            double minDh = m.cone.coneSpacingWorld, maxDh = minDh;
            for (const forest::TwigPlacement& t : m.twigs) {
                const double dh = forest::twigConeSpacingWorld(m.cone, t);
                minDh = std::min(minDh, dh);
                maxDh = std::max(maxDh, dh);
            }
            // Ray cast once per needle shape and kept on disk (forest::defaultTwigLightCacheDir):
            // ~1-4 s per prototype on two cores the first time.
            const forest::TwigLightTable table =
                forest::twigLightTable(np, minDh / np.needleLengthWorld, maxDh / np.needleLengthWorld, 12000, 150000, 1,
                                       0, forest::defaultTwigLightCacheDir());
            s.bases.z = static_cast<std::uint32_t>(twigLight.size());
            twigLight.insert(twigLight.end(), table.entries.begin(), table.entries.end());
        }

        p.clusters = treeClusters(m);
        s.bases.x = static_cast<std::uint32_t>(clusterSpheres.size());
        for (const ClusterSphere& c : p.clusters.spheres) clusterSpheres.emplace_back(c.centreTree, c.radiusTree);
        std::vector<glm::vec3> keys;
        std::size_t needleCount = 0;
        if (needleStrips) {
            const std::vector<NeedleGpu> items = explicitNeedles(m);
            for (const NeedleGpu& n : items) keys.push_back(glm::vec3(n.baseLength) + glm::vec3(n.directionRadius) * (0.5f * n.baseLength.w));
            buildKind(items, keys, p.clusters.needleCluster, p.clusters.count(), needles, p.needles);
            needleCount = items.size();
        }

        const std::vector<SegmentGpu> segments = branchSegments(m);
        keys.clear();
        for (const SegmentGpu& w : segments) keys.push_back(glm::vec3(w.baseLength) + glm::vec3(w.axisRadiusBase) * (0.5f * w.baseLength.w));
        buildKind(segments, keys, p.clusters.woodCluster, p.clusters.count(), wood, p.wood);

        const std::vector<ConeGpu> coneItems = needleCones(m);
        keys.clear();
        const float reach = static_cast<float>(0.5 * m.cone.axialReachWorld);
        for (const ConeGpu& c : coneItems) keys.push_back(glm::vec3(c.apex) + glm::vec3(c.axis) * reach);
        buildKind(coneItems, keys, p.clusters.coneCluster, p.clusters.count(), cones, p.cones);

        const std::vector<TwigGpu> twigItems = twigCylinders(m);
        keys.clear();
        for (const TwigGpu& t : twigItems) keys.push_back(glm::vec3(t.baseLength) + glm::vec3(t.axisSpacing) * (0.5f * t.baseLength.w));
        buildKind(twigItems, keys, p.clusters.twigCluster, p.clusters.count(), twigs, p.twigs);

        maxItems = std::max({maxItems, needleCount, segments.size(), coneItems.size(), twigItems.size()});
        prototypes_.push_back(std::move(p));
        shading.push_back(s);
    }
    // The merged buffers: one per kind and table, whatever the number of prototypes.
    auto upload = [&](const auto& staging, KindBuffers& b) {
        b.items = gl::staticBuffer(staging.items, geometryBytes_);
        b.orders = gl::staticBuffer(staging.orders, geometryBytes_);
        b.clusters = gl::staticBuffer(staging.clusters, geometryBytes_);
    };
    upload(needles, needles_);
    upload(wood, wood_);
    upload(cones, cones_);
    upload(twigs, twigs_);
    shading_ = gl::staticBuffer(shading, geometryBytes_);
    twigLightTables_ = gl::staticBuffer(twigLight, geometryBytes_);
    clusterSpheres_ = gl::staticBuffer(clusterSpheres, geometryBytes_);
    // Level 4: the whole tree, integrated from level 3's twigs and wood (the same tables).
    if (wholeTrees) {
        std::vector<TreeVolumeInputs> volumeInputs;
        for (std::size_t i = 0; i < world.prototypes.size(); ++i) {
            // Level 4 has one bark colour a prototype: the wood's area-weighted mean of its
            // colour by height (the wood is one density in its grid, not split by height).
            scene::Material bark = world.prototypes[i].bark;
            bark.diffuse = world::meanBarkDiffuse(world.prototypes[i]);
            volumeInputs.push_back({&world.prototypes[i].model, world.prototypes[i].needle, bark,
                                    prototypes_[i].coneUnion, prototypes_[i].twigOverlap,
                                    prototypes_[i].crownOverlap.twigs});
        }
        // The tables are made once per process and prototype (tableCache.treeVolumes(): memory,
        // then disk), shared with the sun's view and the sky grids.
        treeVolumes_ = std::make_unique<TreeVolumePass>(shaders, volumeInputs, variant, &tableCache.treeVolumes());
        geometryBytes_ += treeVolumes_->bytes();
        volumeLayerCull_ = glGetUniformLocation(treeVolumes_->program(), "uLayerCull");
        volumeCountMarches_ = glGetUniformLocation(treeVolumes_->program(), "uCountMarches");
        volumeFootprintMarch_ = glGetUniformLocation(treeVolumes_->program(), "uFootprintMarch");
        if (!variant.shadowCaster) {
            layerComposite_ = shaders.program({"fullscreen.vert", "lod/tree_layer.frag"});
            layerDepth_ = shaders.program({"fullscreen.vert", "lod/tree_layer_depth.frag"});
            layerUpsample_ = shaders.program({"fullscreen.vert", "lod/tree_layer_upsample.frag"});
            layerDepthFramePerLayer_ = glGetUniformLocation(layerDepth_.id(), "uFramePerLayer");
            layerUpsampleLayerPerFrame_ = glGetUniformLocation(layerUpsample_.id(), "uLayerPerFrame");
        }
        marchCounts_ = gl::dynamicBuffer(2 * sizeof(std::uint32_t));
        const std::uint32_t zero = 0;
        glClearNamedBufferData(marchCounts_.id(), GL_R32UI, GL_RED_INTEGER, GL_UNSIGNED_INT, &zero);
    }
    // Level 4 draws one strip-like square per tree through the same index buffer.
    maxItems = std::max(maxItems, world.instances.size());
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
    glUseProgram(0);
    // The strips' triangles (0, 1, 2), (2, 1, 3) of item i's corners 4i .. 4i + 3.
    std::vector<std::uint32_t> indices;
    indices.reserve(6 * maxItems);
    for (std::uint32_t i = 0; i < maxItems; ++i)
        for (std::uint32_t c : {0u, 1u, 2u, 2u, 1u, 3u}) indices.push_back(4 * i + c);
    stripIndices_ = gl::staticBuffer(indices, geometryBytes_);
    glVertexArrayElementBuffer(emptyVao_.id(), stripIndices_.id());
    // Every instance, resident; the draw records pick them.
    std::vector<TreeInstanceGpu> instances;
    instances.reserve(world.instances.size());
    for (const forest::TreeInstance& t : world.instances)
        instances.push_back({glm::vec4(t.position, t.scale), glm::vec4(t.tint, t.rotationY)});
    instances_ = gl::staticBuffer(instances, instanceBytes_);
    std::vector<std::uint32_t> prototypeOf;
    prototypeOf.reserve(world.instances.size());
    for (const forest::TreeInstance& t : world.instances) prototypeOf.push_back(static_cast<std::uint32_t>(t.prototype));
    instancePrototypes_ = gl::staticBuffer(prototypeOf, instanceBytes_);
    // The CPU path: two records per tree, a tree in a fade band is drawn at two levels.
    const std::size_t slots = 2 * world.instances.size() + 1;
    recordData_.reserve(slots);
    layerOrder_.reserve(slots);
    records_ = gl::dynamicBuffer(static_cast<GLsizeiptr>(slots * sizeof(LodDrawRecord)));
    exactOrder_Buffer_ = gl::dynamicBuffer(static_cast<GLsizeiptr>(maxItems * sizeof(std::uint32_t)));
    // The GPU-driven frames (not the sun's view, which stays on the CPU path).
    if (!variant.shadowCaster && gpuLodSupported()) {
        std::vector<LodPrototypeItems> counts;
        auto u = [](GLint v) { return static_cast<std::uint32_t>(v); };
        for (const PrototypeGpu& p : prototypes_)
            counts.push_back({u(p.needles.count), u(p.wood.count), u(p.cones.count), u(p.twigs.count),
                              glm::uvec4(u(p.needles.orderFirst), u(p.wood.orderFirst), u(p.cones.orderFirst), u(p.twigs.orderFirst))});
        gpu_ = std::make_unique<GpuLod>(shaders, world, counts, treeVolumes_ != nullptr);
    }
}

LodPass::LodProgram::LodProgram(gl::Program p) : program(std::move(p)) {
    const GLuint id = program.id();
    fade = glGetUniformLocation(id, "uFade");
    lodDraw = glGetUniformLocation(id, "uLodDraw");
    frustum = glGetUniformLocation(id, "uFrustum");
    woodPass = glGetUniformLocation(id, "uWoodPass");
}

void LodPass::bindKind(const KindBuffers& kind) const {
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, kTreeItemBinding, kind.items.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, kItemClusterBinding, kind.clusters.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, kLodOrderBinding, kind.orders.id());
}

void LodPass::bindShared() const {
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, kTreeInstanceBinding, instances_.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, kTreePrototypeBinding, instancePrototypes_.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, kLodPrototypeShadingBinding, shading_.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, kClusterSphereBinding, clusterSpheres_.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, kConeTableBinding, coneTables_.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, kTwigLightTableBinding, twigLightTables_.id());
}

void LodPass::drawKind(const LodProgram& lp, const KindBuffers& buffers, const Kind& kind, int slot, int bucket,
                       GLenum mode, const forest::TreeInstance& tree, glm::vec3 eye) {
    if (kind.count <= 0) return;
    const GLuint id = lp.program.id();
    glUseProgram(id);
    // The record through the base instance (or the uniform without draw parameters).
    if (lp.lodDraw >= 0) glProgramUniform1i(id, lp.lodDraw, slot);
    bindKind(buffers);
    GLint first = kind.orderFirst + bucket * kind.count; // the bucket's order, through the first vertex
    if (exactOrder_) {
        // Exact: the items' own distances to the eye, farthest first.
        std::vector<glm::vec3> world(kind.keyPoints.size());
        for (std::size_t i = 0; i < world.size(); ++i) world[i] = treePointToWorld(tree, kind.keyPoints[i]);
        std::vector<std::uint32_t> order(world.size());
        for (std::uint32_t i = 0; i < order.size(); ++i) order[i] = i;
        std::vector<float> d2(world.size());
        for (std::size_t i = 0; i < world.size(); ++i) d2[i] = glm::dot(world[i] - eye, world[i] - eye);
        std::stable_sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) { return d2[a] > d2[b]; });
        for (std::uint32_t& o : order) o += static_cast<std::uint32_t>(kind.first); // merged item indices
        glNamedBufferSubData(exactOrder_Buffer_.id(), 0, static_cast<GLsizeiptr>(order.size() * sizeof(std::uint32_t)), order.data());
        glBindBufferBase(GL_SHADER_STORAGE_BUFFER, kLodOrderBinding, exactOrder_Buffer_.id());
        first = 0;
    }
    // One vertex run over all the items (lod_items.glsl): one instance, whose base instance is
    // the draw's record. Strips indexed, 4 vertices each, so that each corner is shaded once;
    // their base vertex (4 per item) selects the order.
    if (mode == GL_POINTS) glDrawArraysInstancedBaseInstance(GL_POINTS, first, kind.count, 1, static_cast<GLuint>(slot));
    else
        glDrawElementsInstancedBaseVertexBaseInstance(GL_TRIANGLES, 6 * kind.count, GL_UNSIGNED_INT, nullptr, 1, 4 * first,
                                                      static_cast<GLuint>(slot));
    ++frame_.drawCalls;
}

void LodPass::setFrustum(const Frustum& f) {
    for (const LodProgram* lp : {&needleProgram_, &woodProgram_, &coneProgram_, &coneResolvedProgram_, &twigProgram_})
        if (lp->frustum >= 0) glProgramUniform4fv(lp->program.id(), lp->frustum, 6, &f.planes[0].x);
}

bool LodPass::coneResolved(const LodTreeDraw& d, float pixelAngle, glm::vec3 eye) const {
    const forest::TreeInstance& t = world_.instances[d.instance];
    const forest::TreeModel& m = world_.prototypes[t.prototype].model;
    const glm::vec3 centre = treePointToWorld(t, glm::vec3(m.sphereCentre));
    // The tree's nearest cones: at the near side of its sphere (at least one cone away).
    const float coneWorld = 2.0f * t.scale * static_cast<float>(m.cone.rimRadiusWorld);
    const float nearest = std::max(glm::length(centre - eye) - t.scale * static_cast<float>(m.sphereRadiusWorld), coneWorld);
    return coneWorld / (pixelAngle * nearest) >= kResolvedConePixels;
}

std::int64_t LodPass::culledItems(const Kind& kind, int maskOffset) const {
    if (maskOffset < 0) return 0;
    std::int64_t culled = 0;
    for (std::size_t c = 0; c < kind.perCluster.size(); ++c)
        if ((maskData_[static_cast<std::size_t>(maskOffset) + c / 32] & (1u << (c % 32))) == 0) culled += kind.perCluster[c];
    return culled;
}

CrownOcclusion parseCrownOcclusion(const std::string& mode, const std::string& key) {
    if (mode == "off") return CrownOcclusion::Off;
    if (mode == "layer") return CrownOcclusion::Layer;
    if (mode == "cull") return CrownOcclusion::Cull;
    throw InputError(key, "expected \"cull\", \"layer\" or \"off\", got \"" + mode + "\"");
}

void LodPass::setCountMarches(bool on) {
    countMarches_ = on;
    if (on && marchCounts_) {
        const std::uint32_t zero = 0;
        glClearNamedBufferData(marchCounts_.id(), GL_R32UI, GL_RED_INTEGER, GL_UNSIGNED_INT, &zero);
    }
}

TreeMarchCounts LodPass::readMarchCounts() {
    if (!marchCounts_) return {};
    std::uint32_t c[2] = {0, 0};
    glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
    glGetNamedBufferSubData(marchCounts_.id(), 0, sizeof c, c);
    const std::uint32_t zero = 0;
    glClearNamedBufferData(marchCounts_.id(), GL_R32UI, GL_RED_INTEGER, GL_UNSIGNED_INT, &zero);
    return {c[0], c[1]};
}

bool LodPass::beginSplats(const TreeLayerTarget* reduced) {
    if (!treeVolumes_) return false;
    if (reduced) {
        if (splatSubPixel_ && !variant_.shadowCaster && reduced->layerDepthTexture != 0)
            treeVolumes_->beginSplats(reduced->layerWidth, reduced->layerHeight, reduced->layerDepthTexture);
        else
            treeVolumes_->endSplats();
        return treeVolumes_->splatting();
    }
    // The frame's depth so far: the bound framebuffer's depth attachment, where it is a texture.
    GLuint depth = 0;
    GLint fbo = 0;
    glGetIntegerv(GL_DRAW_FRAMEBUFFER_BINDING, &fbo);
    if (fbo != 0) {
        GLint type = GL_NONE, name = 0;
        glGetNamedFramebufferAttachmentParameteriv(static_cast<GLuint>(fbo), GL_DEPTH_ATTACHMENT,
                                                   GL_FRAMEBUFFER_ATTACHMENT_OBJECT_TYPE, &type);
        if (type == GL_TEXTURE)
            glGetNamedFramebufferAttachmentParameteriv(static_cast<GLuint>(fbo), GL_DEPTH_ATTACHMENT,
                                                       GL_FRAMEBUFFER_ATTACHMENT_OBJECT_NAME, &name);
        depth = static_cast<GLuint>(name);
    }
    GLint viewport[4] = {0, 0, 0, 0};
    glGetIntegerv(GL_VIEWPORT, viewport);
    if (splatSubPixel_ && !variant_.shadowCaster && depth != 0)
        treeVolumes_->beginSplats(viewport[2], viewport[3], depth);
    else
        treeVolumes_->endSplats();
    return treeVolumes_->splatting();
}

void LodPass::setVolumeUniforms(bool layerCull, bool reducedLayer) {
    const GLuint id = treeVolumes_->program();
    glProgramUniform1i(id, volumeLayerCull_, layerCull ? 1 : 0);
    glProgramUniform1i(id, volumeCountMarches_, countMarches_ ? 1 : 0);
    glProgramUniform1i(id, volumeFootprintMarch_, footprintMarch_ && reducedLayer ? 1 : 0);
    if (countMarches_) glBindBufferBase(GL_SHADER_STORAGE_BUFFER, kTreeMarchCountBinding, marchCounts_.id());
}

// The splatted sub-pixel trees over the bound target (TreeVolumePass::compositeSplats): under
// what is there (a reduced layer's crowns) or over it (the frame, before level 4's draws).
void LodPass::compositeSplats(bool under) {
    glBindVertexArray(emptyVao_.id());
    treeVolumes_->compositeSplats(under);
    ++frame_.drawCalls;
}

void LodPass::drawLayerDepth(const TreeLayerTarget& layer) {
    // Written with the colour masked.
    glBindFramebuffer(GL_FRAMEBUFFER, layer.layerFramebuffer);
    glViewport(0, 0, layer.layerWidth, layer.layerHeight);
    GLint depthFunc = GL_GREATER;
    glGetIntegerv(GL_DEPTH_FUNC, &depthFunc);
    glColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
    glDepthMask(GL_TRUE);
    glDepthFunc(GL_ALWAYS);
    glUseProgram(layerDepth_.id());
    glProgramUniform2f(layerDepth_.id(), layerDepthFramePerLayer_,
                       static_cast<float>(layer.width) / static_cast<float>(layer.layerWidth),
                       static_cast<float>(layer.height) / static_cast<float>(layer.layerHeight));
    glBindTextureUnit(7, layer.frameDepthTexture);
    glBindVertexArray(emptyVao_.id());
    glDrawArrays(GL_TRIANGLES, 0, 3);
    ++frame_.drawCalls;
    glBindTextureUnit(7, 0);
    glDepthFunc(static_cast<GLenum>(depthFunc));
    glDepthMask(GL_FALSE);
    glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
}

// The tree layer (docs/lod.md): "under" front to back equals "over" back to front, C = Σ_i
// T_<i c_i + T_all B with T_<i the transmittance of the crowns before crown i; so the layer
// (Σ_i T_<i c_i, 1 − T_all) laid over the frame B gives the image of the back-to-front draw.
void LodPass::drawTreeLayer(const TreeLayerTarget& layer, int firstSlot, int count) {
    const bool cull = crownOcclusion_ == CrownOcclusion::Cull;
    const bool reduced = layer.reduced();
    glBindFramebuffer(GL_FRAMEBUFFER, layer.layerFramebuffer);
    if (reduced) {
        // The layer's own depth (drawLayerDepth, unless drawGpu made it for the splats' fit);
        // then the crowns at the layer's size, with the frame uniforms of that viewport (its
        // pixel angle).
        if (!layerDepthReady_) drawLayerDepth(layer);
        glViewport(0, 0, layer.layerWidth, layer.layerHeight);
        glBindBufferBase(GL_UNIFORM_BUFFER, kFrameUniformBinding, layer.layerUniforms);
    }
    const float clear[4] = {0, 0, 0, 0};
    glClearNamedFramebufferfv(layer.layerFramebuffer, GL_COLOR, 0, clear);
    glBlendFunc(GL_ONE_MINUS_DST_ALPHA, GL_ONE); // dst += (1 − dst.a) src, premultiplied
    // The footprint march only in a layer of kFootprintMarchResolution or less (setFootprintMarch).
    setVolumeUniforms(cull, reduced && layer.layerHeight <= kFootprintMarchResolution * layer.height + 0.5);
    // The slices: a crown reads what the slices before its own wrote (legal after the barrier;
    // what its own slice writes meanwhile it may or may not see, either way within the bound
    // of lod/tree_volume.frag, since the layer's alpha only grows).
    if (cull) glBindTextureUnit(kTreeLayerUnit, layer.layerTexture);
    int first = 0, size = kTreeLayerFirstSlice;
    for (int k = 0; k < kTreeLayerSlices; ++k) {
        if (count >= 0 && first >= count) break;
        if (k > 0 && cull) glTextureBarrier();
        if (count < 0) {
            treeVolumes_->drawIndirect(static_cast<GLintptr>(k) * 5 * static_cast<GLintptr>(sizeof(std::uint32_t)));
        } else {
            const int end = k == kTreeLayerSlices - 1 ? count : std::min(count, first + size);
            treeVolumes_->draw(firstSlot + first, end - first);
        }
        ++frame_.drawCalls;
        first += size;
        size *= 2;
    }
    if (cull) glBindTextureUnit(kTreeLayerUnit, 0);
    // The layer over the frame (premultiplied over), every pixel once; a reduced one upsampled
    // along the frame's depth edges (lod/tree_layer_upsample.frag).
    // The splatted trees (both paths' in a reduced layer, fitted in its texels): under its crowns.
    if (reduced && treeVolumes_->splatting()) {
        compositeSplats(true);
    }
    glBindFramebuffer(GL_FRAMEBUFFER, layer.frameFramebuffer);
    // The CPU path's splatted trees at full resolution under the layer (the GPU path laid them
    // after its fit).
    if (!reduced && count >= 0 && treeVolumes_->splatting()) {
        compositeSplats(false);
    }
    glBlendFunc(GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
    glDisable(GL_DEPTH_TEST);
    glBindTextureUnit(kTreeLayerUnit, layer.layerTexture);
    glBindVertexArray(emptyVao_.id());
    if (reduced) {
        glBindBufferBase(GL_UNIFORM_BUFFER, kFrameUniformBinding, layer.frameUniforms);
        glViewport(0, 0, layer.width, layer.height);
        glUseProgram(layerUpsample_.id());
        glProgramUniform2f(layerUpsample_.id(), layerUpsampleLayerPerFrame_,
                           static_cast<float>(layer.layerWidth) / static_cast<float>(layer.width),
                           static_cast<float>(layer.layerHeight) / static_cast<float>(layer.height));
        glBindTextureUnit(7, layer.layerDepthTexture);
        glBindTextureUnit(8, layer.frameDepthTexture);
        glDrawArrays(GL_TRIANGLES, 0, 3);
        glBindTextureUnit(7, 0);
        glBindTextureUnit(8, 0);
    } else {
        glUseProgram(layerComposite_.id());
        glDrawArrays(GL_TRIANGLES, 0, 3);
    }
    ++frame_.drawCalls;
    glBindTextureUnit(kTreeLayerUnit, 0);
    glEnable(GL_DEPTH_TEST);
}

void LodPass::draw(const std::vector<LodTreeDraw>& drawsIn, glm::vec3 eye, const Frustum& frustum, float pixelAngle,
                   const TreeLayerTarget* layer) {
    frame_ = {};
    if (drawsIn.empty()) return;
    // Through the tree layer: level 4's draws first, front to back (the reverse of their
    // back-to-front order), then the others as they came, as the GPU path draws them.
    const bool throughLayer = layer && layer->layerFramebuffer != 0 && crownOcclusion_ != CrownOcclusion::Off &&
                              treeVolumes_ && !variant_.shadowCaster;
    if (throughLayer) {
        layerOrder_.clear();
        for (auto d = drawsIn.rbegin(); d != drawsIn.rend(); ++d)
            if (d->level == 4) layerOrder_.push_back(*d);
        for (const LodTreeDraw& d : drawsIn)
            if (d.level != 4) layerOrder_.push_back(d);
    }
    const std::vector<LodTreeDraw>& draws = throughLayer ? layerOrder_ : drawsIn;
    // CONIFER_GPU_LOD_TIMING=1: this pass's CPU time, as drawGpu's draws print theirs.
    static const bool timing = [] {
        const char* e = std::getenv("CONIFER_GPU_LOD_TIMING");
        return e && std::string(e) == "1";
    }();
    const auto drawStart = std::chrono::steady_clock::now();
    recordData_.clear();
    maskData_.clear();
    maskOffsets_.clear();
    for (const LodTreeDraw& d : draws) {
        const forest::TreeInstance& t = world_.instances[d.instance];
        int offset = -1;
        // Level 4 draws one proxy for the whole tree (lod/tree_volume.vert reads no cluster
        // mask): testing its twig clusters (~6 900 a tree on the forest view) was ~16 % of that
        // view's frame at 320x180, for nothing.
        if (d.crossesFrustum && clusterCulling_ && d.level != 4) {
            const TreeClusters& clusters = prototypes_[t.prototype].clusters;
            offset = static_cast<int>(maskData_.size());
            frame_.clustersCulled += clusterVisibility(clusters, t, frustum, eye, pixelAngle, maskData_);
            frame_.clustersTested += clusters.count();
        }
        maskOffsets_.push_back(offset);
        recordData_.push_back({d.instance, d.weight, d.woodWeight, offset});
    }
    glNamedBufferSubData(records_.id(), 0, static_cast<GLsizeiptr>(recordData_.size() * sizeof(LodDrawRecord)), recordData_.data());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, kLodDrawRecordBinding, records_.id());
    bindShared();
    setFrustum(frustum);
    if (!maskData_.empty()) {
        // Grown (doubling) only when a frame has more crossing trees than any before.
        if (maskData_.size() > maskCapacityWords_) {
            maskCapacityWords_ = std::max(2 * maskCapacityWords_, maskData_.size());
            maskBuffer_ = gl::dynamicBuffer(static_cast<GLsizeiptr>(maskCapacityWords_ * sizeof(std::uint32_t)));
        }
        glNamedBufferSubData(maskBuffer_.id(), 0, static_cast<GLsizeiptr>(maskData_.size() * sizeof(std::uint32_t)), maskData_.data());
        glBindBufferBase(GL_SHADER_STORAGE_BUFFER, kClusterMaskBinding, maskBuffer_.id());
    }
    glBindVertexArray(emptyVao_.id());
    glEnable(GL_PROGRAM_POINT_SIZE);

    auto bucketOf = [&](const LodTreeDraw& d) {
        const forest::TreeInstance& t = world_.instances[d.instance];
        const glm::vec3 centre = treePointToWorld(t, glm::vec3(world_.prototypes[t.prototype].model.sphereCentre));
        const glm::vec3 view = centre - eye;
        const float len = glm::length(view);
        return orderBucket(worldDirToTree(t, len > 0 ? view / len : glm::vec3(0, 0, -1)));
    };

    // Wood at least a pixel wide: opaque, with depth writes, so that whatever lies behind it
    // (drawn later, blended) is hidden; the order does not matter here.
    // The sun's view (variant_.shadowCaster) sums every layer's optical depth: additive, no
    // depth writes, in both phases.
    const bool caster = variant_.shadowCaster;
    if (caster) {
        glEnable(GL_BLEND);
        glBlendFunc(GL_ONE, GL_ONE);
        glDepthMask(GL_FALSE);
    } else {
        glDisable(GL_BLEND);
        glDepthMask(GL_TRUE);
    }
    glProgramUniform1i(woodProgram_.program.id(), woodProgram_.woodPass, 1);
    for (std::size_t i = 0; i < draws.size(); ++i) {
        if (!draws[i].drawWood || draws[i].level == 4) continue;
        const forest::TreeInstance& tree = world_.instances[draws[i].instance];
        const PrototypeGpu& p = prototypes_[tree.prototype];
        drawKind(woodProgram_, wood_, p.wood, static_cast<int>(i), bucketOf(draws[i]), GL_TRIANGLES, tree, eye);
    }

    // Everything else blended back to front (premultiplied), without depth writes.
    glEnable(GL_BLEND);
    glBlendEquation(GL_FUNC_ADD);
    glBlendFunc(GL_ONE, caster ? GL_ONE : GL_ONE_MINUS_SRC_ALPHA);
    glDepthMask(GL_FALSE);
    glProgramUniform1i(woodProgram_.program.id(), woodProgram_.woodPass, 2);
    for (std::size_t i = 0; i < draws.size(); ++i) {
        const LodTreeDraw& d = draws[i];
        const forest::TreeInstance& tree = world_.instances[d.instance];
        const PrototypeGpu& p = prototypes_[tree.prototype];
        const int slot = static_cast<int>(i);
        const int bucket = bucketOf(d);
        const int mask = maskOffsets_[i];
        auto countDrawn = [&](const Kind& kind, std::int64_t& drawn) {
            const std::int64_t culled = culledItems(kind, mask);
            drawn += kind.count - culled;
            frame_.proxiesCulled += culled;
        };
        if (d.level == 4 && treeVolumes_) {
            // Level 4: consecutive trees in one draw, of any prototypes (their slots are
            // consecutive, back to front; each tree's weight is its record's); through the
            // layer: all of them, the first slots, front to back.
            std::size_t j = i + 1;
            while (j < draws.size() && draws[j].level == 4) ++j;
            // The trees of one pixel splatted by their proxy fit (each fit of the run's slices),
            // laid over the frame under the others (beginSplats).
            const bool splat = beginSplats(throughLayer && layer->reduced() ? layer : nullptr);
            if (throughLayer) {
                drawTreeLayer(*layer, slot, static_cast<int>(j - i));
            } else {
                setVolumeUniforms(false);
                treeVolumes_->fitProxies(slot, static_cast<int>(j - i));
                if (splat) compositeSplats(false);
                treeVolumes_->drawFitted(slot, static_cast<int>(j - i));
                ++frame_.drawCalls;
            }
            treeVolumes_->endSplats();
            frame_.treeVolumes += static_cast<std::int64_t>(j - i);
            i = j - 1;
            glBindVertexArray(emptyVao_.id());
            continue;
        }
        if (d.drawWood) {
            drawKind(woodProgram_, wood_, p.wood, slot, bucket, GL_TRIANGLES, tree, eye);
            countDrawn(p.wood, frame_.woodStrips);
        }
        if (d.level == 1) {
            drawKind(needleProgram_, needles_, p.needles, slot, bucket, GL_TRIANGLES, tree, eye);
            countDrawn(p.needles, frame_.needleStrips);
        } else if (d.level == 2 && coneResolved(d, pixelAngle, eye)) {
            drawKind(coneResolvedProgram_, cones_, p.cones, slot, bucket, GL_TRIANGLES, tree, eye);
            const std::int64_t before = frame_.conePoints;
            countDrawn(p.cones, frame_.conePoints);
            frame_.conesResolved += frame_.conePoints - before;
        } else if (d.level == 2) {
            drawKind(coneProgram_, cones_, p.cones, slot, bucket, GL_POINTS, tree, eye);
            countDrawn(p.cones, frame_.conePoints);
        } else {
            drawKind(twigProgram_, twigs_, p.twigs, slot, bucket, GL_TRIANGLES, tree, eye);
            countDrawn(p.twigs, frame_.twigStrips);
        }
    }
    glDisable(GL_BLEND);
    glDepthMask(GL_TRUE);
    glDisable(GL_PROGRAM_POINT_SIZE);
    if (timing)
        std::fprintf(stderr, "lod_pass: CPU path %zu draws' pass %.2f ms (CPU, no finish)\n", draws.size(),
                     std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - drawStart).count());
}

} // namespace conifer::render

namespace conifer::render {

void LodPass::multiDraw(const LodProgram& lp, GLenum mode, GLintptr commands, LodProgramKind group) {
    const GLsizei capacity = gpu_->capacity();
    if (capacity <= 0) return;
    glUseProgram(lp.program.id());
    const void* indirect = reinterpret_cast<const void*>(commands);
    // The group's draws, back to front across prototypes, as many as the compute pass counted
    // (or its whole section, the unused commands empty, without GL_ARB_indirect_parameters).
    if (gpu_->indirectCount()) {
        const GLintptr count = gpu_->countOffset(group);
        if (mode == GL_POINTS) glMultiDrawArraysIndirectCountARB(GL_POINTS, indirect, count, capacity, 0);
        else glMultiDrawElementsIndirectCountARB(GL_TRIANGLES, GL_UNSIGNED_INT, indirect, count, capacity, 0);
    } else {
        if (mode == GL_POINTS) glMultiDrawArraysIndirect(GL_POINTS, indirect, capacity, 0);
        else glMultiDrawElementsIndirect(GL_TRIANGLES, GL_UNSIGNED_INT, indirect, capacity, 0);
    }
    ++frame_.drawCalls;
}

void LodPass::drawGpu(const GpuLodFrame& f) {
    frame_ = {};
    GpuLodFrame in = f;
    in.instances = instances_.id();
    in.prototypes = instancePrototypes_.id();
    // Level 4's trees of one pixel splatted: the cull leaves them out of the volume draw and
    // the proxy fit splats them; in a reduced layer, whose proxies are fitted in its texels (its
    // pixel angle, not the cull's), the fit alone decides and marks them not drawn.
    const bool reducedIn = f.volumesFrontToBack && f.layer.layerFramebuffer != 0 && f.layer.reduced();
    const bool splat = beginSplats(reducedIn ? &f.layer : nullptr);
    in.splatSubPixel = splat && !reducedIn;
    gpu_->run(in);
    // CONIFER_GPU_LOD_TIMING=1: the draws' CPU time (llvmpipe: their vertex stages run in the calls).
    static const bool timing = [] {
        const char* e = std::getenv("CONIFER_GPU_LOD_TIMING");
        return e && std::string(e) == "1";
    }();
    const auto drawStart = std::chrono::steady_clock::now();
    // With the timing, each step is also finished and timed on its own (diagnosis only: the
    // glFinish serialises what llvmpipe overlaps), level 4's vertex stage apart from its
    // rasterisation (the same draw once with GL_RASTERIZER_DISCARD first).
    auto lapStart = drawStart;
    auto lap = [&](const char* what) {
        if (!timing) return;
        glFinish();
        const auto t = std::chrono::steady_clock::now();
        std::fprintf(stderr, "gpu_lod: draw step %s %.2f ms\n", what, std::chrono::duration<double, std::milli>(t - lapStart).count());
        lapStart = t;
    };
    lap("before the draws");

    bindShared();
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, kLodDrawRecordBinding, gpu_->records());
    glBindBuffer(GL_DRAW_INDIRECT_BUFFER, gpu_->elementCommands());
    if (gpu_->indirectCount()) glBindBuffer(GL_PARAMETER_BUFFER_ARB, gpu_->counters());
    setFrustum(f.frustum);
    glBindVertexArray(emptyVao_.id());
    glEnable(GL_PROGRAM_POINT_SIZE);
    // The wood of programs 1-4 (sections 0-3) and the items of each program.
    constexpr LodProgramKind itemPrograms[] = {LodProgramKind::Twigs, LodProgramKind::Sprites, LodProgramKind::Resolved,
                                               LodProgramKind::Needles};

    // Wood at least a pixel wide first, opaque with depth writes (LodPass::draw).
    glDisable(GL_BLEND);
    glDepthMask(GL_TRUE);
    glProgramUniform1i(woodProgram_.program.id(), woodProgram_.woodPass, 1);
    bindKind(wood_);
    for (int s = 0; s < 4; ++s) multiDraw(woodProgram_, GL_TRIANGLES, gpu_->elementOffset(s), itemPrograms[s]);
    lap("opaque wood");

    // Then the blended levels far to near (4, 3, 2, 1), each level's draws of every prototype
    // back to front: per program its thin wood, then its items (docs/lod.md, "GPU-driven
    // frames", on how this differs from the CPU path's per-tree interleaving). Level 4's
    // volumes are one draw, every prototype's trees back to front (TreeVolumePass's atlases).
    glEnable(GL_BLEND);
    glBlendEquation(GL_FUNC_ADD);
    glBlendFunc(GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
    glDepthMask(GL_FALSE);
    glProgramUniform1i(woodProgram_.program.id(), woodProgram_.woodPass, 2);
    if (treeVolumes_) {
        // The proxies once per tree, then the volumes' vertices read them. They are fitted in
        // the pixels they are drawn in: a reduced tree layer's (its frame uniforms).
        const bool throughLayer = f.volumesFrontToBack && f.layer.layerFramebuffer != 0;
        const bool reducedLayer = throughLayer && f.layer.reduced();
        if (reducedLayer && splat) {
            // The splats' depth test reads the layer's own depth: made before the fit.
            drawLayerDepth(f.layer);
            layerDepthReady_ = true;
            glBindFramebuffer(GL_FRAMEBUFFER, f.layer.frameFramebuffer);
            glViewport(0, 0, f.layer.width, f.layer.height);
        }
        if (reducedLayer) glBindBufferBase(GL_UNIFORM_BUFFER, kFrameUniformBinding, f.layer.layerUniforms);
        treeVolumes_->fitProxiesIndirect(gpu_->counters(), gpu_->dispatchArguments(), gpu_->proxyDispatchOffset(),
                                         gpu_->volumeSlots());
        if (reducedLayer) glBindBufferBase(GL_UNIFORM_BUFFER, kFrameUniformBinding, f.layer.frameUniforms);
        lap("level 4 proxies (compute)");
        if (splat && !reducedLayer) {
            // The splatted trees over the frame, under level 4's draws (glsl/lod/tree_splat.frag;
            // in a reduced layer, drawTreeLayer lays them under its crowns).
            compositeSplats(false);
            lap("level 4 splat composite");
        }
        glBindBuffer(GL_DRAW_INDIRECT_BUFFER, gpu_->volumeCommands());
        if (throughLayer) {
            drawTreeLayer(f.layer, 0, -1);
        } else {
            setVolumeUniforms(false);
            if (timing) {
                glEnable(GL_RASTERIZER_DISCARD);
                treeVolumes_->drawIndirect(0);
                glDisable(GL_RASTERIZER_DISCARD);
                lap("level 4 vertex stage alone (discarded, timing only)");
            }
            treeVolumes_->drawIndirect(0);
            ++frame_.drawCalls;
        }
        treeVolumes_->endSplats();
        layerDepthReady_ = false;
        lap("level 4");
        glBindVertexArray(emptyVao_.id());
        glBindBuffer(GL_DRAW_INDIRECT_BUFFER, gpu_->elementCommands());
        bindShared(); // the volumes bind their own tables
    }
    for (int s = 0; s < 4; ++s) {
        const LodProgramKind group = itemPrograms[s];
        bindKind(wood_);
        multiDraw(woodProgram_, GL_TRIANGLES, gpu_->elementOffset(s), group);
        switch (group) {
        case LodProgramKind::Twigs:
            bindKind(twigs_);
            multiDraw(twigProgram_, GL_TRIANGLES, gpu_->elementOffset(4), group);
            break;
        case LodProgramKind::Sprites:
            bindKind(cones_);
            glBindBuffer(GL_DRAW_INDIRECT_BUFFER, gpu_->arrayCommands());
            multiDraw(coneProgram_, GL_POINTS, 0, group);
            glBindBuffer(GL_DRAW_INDIRECT_BUFFER, gpu_->elementCommands());
            break;
        case LodProgramKind::Resolved:
            bindKind(cones_);
            multiDraw(coneResolvedProgram_, GL_TRIANGLES, gpu_->elementOffset(5), group);
            break;
        default:
            bindKind(needles_);
            multiDraw(needleProgram_, GL_TRIANGLES, gpu_->elementOffset(6), group);
            break;
        }
        lap(s == 0 ? "level 3" : s == 1 ? "level 2 sprites" : s == 2 ? "level 2 resolved" : "level 1");
    }
    glBindBuffer(GL_DRAW_INDIRECT_BUFFER, 0);
    if (gpu_->indirectCount()) glBindBuffer(GL_PARAMETER_BUFFER_ARB, 0);
    glDisable(GL_BLEND);
    glDepthMask(GL_TRUE);
    glDisable(GL_PROGRAM_POINT_SIZE);
    if (timing)
        std::fprintf(stderr, "gpu_lod: draws %.2f ms (CPU, no finish)\n",
                     std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - drawStart).count());
}

void LodPass::collectGpuStats() {
    gpu_->collectCounts();
    // What was drawn, from the counters (of this frame, or of the ring's oldest).
    const GpuLodCounts& c = gpu_->counts();
    frame_.woodStrips = frame_.twigStrips = frame_.conePoints = frame_.conesResolved = frame_.needleStrips = 0;
    frame_.treeVolumes = 0;
    if (!c.valid) return;
    const std::size_t protos = prototypes_.size();
    for (std::size_t p = 0; p < protos; ++p) {
        const PrototypeGpu& pg = prototypes_[p];
        auto draws = [&](LodProgramKind k) { return static_cast<std::int64_t>(c.groupDraws[static_cast<std::size_t>(k) * protos + p]); };
        frame_.woodStrips += static_cast<std::int64_t>(c.woodDraws[p]) * pg.wood.count;
        frame_.twigStrips += draws(LodProgramKind::Twigs) * pg.twigs.count;
        frame_.conePoints += (draws(LodProgramKind::Sprites) + draws(LodProgramKind::Resolved)) * pg.cones.count;
        frame_.conesResolved += draws(LodProgramKind::Resolved) * pg.cones.count;
        frame_.needleStrips += draws(LodProgramKind::Needles) * pg.needles.count;
        frame_.treeVolumes += draws(LodProgramKind::Volume);
    }
    frame_.treeSplats = c.splats;
}

} // namespace conifer::render
