#include "render/gpu_lod.hpp"

#include "render/lod_clusters.hpp"
#include "render/lod_pass.hpp"

#include <algorithm>
#include <bit>
#include <stdexcept>
#include <chrono>
#include <cstdio>
#include <cstdlib>

namespace conifer::render {

namespace {
// Buffer bindings of glsl/lod/gpu_lod.glsl, cull_trees.comp and build_draws.comp.
constexpr unsigned kTreeSphereBinding = 11;
constexpr unsigned kPrototypeBinding = 12;
constexpr unsigned kDrawKeyBinding = 13;
constexpr unsigned kDrawInfoBinding = 14;
constexpr unsigned kCounterBinding = 15;
constexpr unsigned kElementCommandBinding = 16;
constexpr unsigned kArrayCommandBinding = 17;
constexpr unsigned kVolumeCommandBinding = 18;
constexpr int kLocalSize = 64;
constexpr int kStatsCount = 10; // LOD_STATS_COUNT
constexpr int kStatSplats = 9;   // LOD_STAT_SPLATS
constexpr int kStatDraws = 8;   // LOD_STAT_DRAWS
constexpr unsigned kSortDispatchBinding = 20;
constexpr GLsizeiptr kElementCommandBytes = 5 * sizeof(std::uint32_t);
constexpr GLsizeiptr kArrayCommandBytes = 4 * sizeof(std::uint32_t);
constexpr int kElementSections = 7;

GLuint groupsFor(std::uint32_t invocations) { return (invocations + kLocalSize - 1) / kLocalSize; }
} // namespace

std::map<std::string, std::string> lodItemDefines() {
    return {{"LOD_DRAW_PARAMETERS", GLAD_GL_ARB_shader_draw_parameters ? "1" : "0"},
            {"LOD_PROXY_REACH_PIXELS", std::to_string(kProxyReachPixels)}};
}

bool gpuLodSupported(std::string* whyNot) {
    if (!GLAD_GL_ARB_shader_draw_parameters) {
        if (whyNot) *whyNot = "the driver lacks GL_ARB_shader_draw_parameters (the draw records' base instance)";
        return false;
    }
    return true;
}

GpuLod::GpuLod(const gl::ShaderLibrary& shaders, const world::World& world, const std::vector<LodPrototypeItems>& items,
               bool wholeTrees)
    : world_(world), wholeTrees_(wholeTrees), indirectCount_(GLAD_GL_ARB_indirect_parameters) {
    cull_ = shaders.program({"lod/cull_trees.comp"});
    build_ = shaders.program({"lod/build_draws.comp"});
    auto loc = [](const gl::Program& p, const char* name) { return glGetUniformLocation(p.id(), name); };
    cullFrustum_ = loc(cull_, "uFrustum");
    cullForced_ = loc(cull_, "uForcedLevel");
    cullFadeBand_ = loc(cull_, "uFadeBand");
    cullWholeTrees_ = loc(cull_, "uWholeTrees");
    cullReach_ = loc(cull_, "uProxyReachPixels");
    cullResolved_ = loc(cull_, "uResolvedConePixels");
    cullBuckets_ = loc(cull_, "uBucketDirections");
    cullSplat_ = loc(cull_, "uSplat");
    buildCulling_ = loc(build_, "uClusterCulling");
    buildVolumeSlices_ = loc(build_, "uVolumeSlices");
    glProgramUniform1i(build_.id(), loc(build_, "uVolumeFirstSlice"), kTreeLayerFirstSlice);

    // Resident: each instance's world bounding sphere, computed as the CPU path computes it
    // (treePointToWorld); its prototype is LodPass's (GpuLodFrame::prototypes).
    const std::size_t n = world.instances.size(), protos = world.prototypes.size();
    std::vector<glm::vec4> spheres;
    spheres.reserve(n);
    for (const forest::TreeInstance& t : world.instances) {
        const forest::TreeModel& m = world.prototypes[t.prototype].model;
        spheres.emplace_back(treePointToWorld(t, glm::vec3(m.sphereCentre)), t.scale * static_cast<float>(m.sphereRadiusWorld));
    }
    spheres_ = gl::staticBuffer(spheres, residentBytes_);

    // Per prototype: its constants (rewritten each frame with the frame's limits).
    prototypeData_.resize(protos);
    for (std::size_t p = 0; p < protos; ++p) {
        const forest::TreeModel& m = world.prototypes[p].model;
        LodPrototypeGpu& g = prototypeData_[p];
        g.sphere = glm::vec4(glm::vec3(m.sphereCentre), static_cast<float>(m.sphereRadiusWorld));
        g.cone = glm::vec4(static_cast<float>(m.cone.rimRadiusWorld), 0, 0, 0);
        g.items = {items[p].needles, items[p].wood, items[p].cones, items[p].twigs};
        g.orderFirst = items[p].orderFirst;
    }
    prototypes_ = gl::dynamicBuffer(static_cast<GLsizeiptr>(std::max<std::size_t>(protos, 1) * sizeof(LodPrototypeGpu)));
    prototypeBytes_ = static_cast<std::int64_t>(sizeof(LodPrototypeGpu));

    // Per frame: two draws per tree at most, a slot each (slot = draw id, lod/cull_trees.comp).
    keyCount_ = static_cast<std::uint32_t>(std::max<std::size_t>(2 * n, 2));
    // lod/gpu_lod.glsl Counters: the groups (one per program, every prototype's draws), the
    // statistics, the wood draws per prototype, the draws per (program, prototype).
    const std::size_t groups = kLodPrograms;
    counterWords_ = static_cast<std::uint32_t>(groups + kStatsCount + protos + kLodPrograms * protos);
    auto frameBuffer = [&](GLsizeiptr bytes) {
        frameBytes_ += bytes;
        return gl::dynamicBuffer(std::max<GLsizeiptr>(bytes, 16));
    };
    keys_ = frameBuffer(static_cast<GLsizeiptr>(keyCount_) * 8);
    // The keys' bits (lod/gpu_lod.glsl): the group below all ones, every draw id.
    groupBits_ = std::max(2, static_cast<int>(std::bit_width(static_cast<unsigned>(groups))));
    if (std::bit_width(static_cast<std::uint64_t>(2 * n)) > static_cast<unsigned>(33 - groupBits_))
        throw std::runtime_error("GpuLod: " + std::to_string(n) + " instances and " + std::to_string(protos) +
                                 " prototypes do not fit the 64-bit draw keys");
    sort_ = std::make_unique<DrawKeySort>(shaders, keyCount_, groupBits_);
    frameBytes_ += sort_->bytes();
    drawInfo_ = frameBuffer(static_cast<GLsizeiptr>(2 * n) * 16);
    records_ = frameBuffer(static_cast<GLsizeiptr>(2 * n) * static_cast<GLsizeiptr>(sizeof(LodDrawRecord)));
    counters_ = frameBuffer(counterWords_ * 4);
    for (gl::Buffer& b : counterRing_) b = frameBuffer(counterWords_ * 4);
    elementCommands_ = frameBuffer(kElementSections * static_cast<GLsizeiptr>(n) * kElementCommandBytes);
    arrayCommands_ = frameBuffer(static_cast<GLsizeiptr>(n) * kArrayCommandBytes);
    volumeCommands_ = frameBuffer(kTreeLayerSlices * kElementCommandBytes);
    counterData_.assign(counterWords_, 0);
    counts_.groupDraws.assign(kLodPrograms * protos, 0);
    counts_.woodDraws.assign(protos, 0);

    // The constants, from their C++ definitions (one source).
    glProgramUniform1f(cull_.id(), cullReach_, kProxyReachPixels);
    glProgramUniform1f(cull_.id(), cullResolved_, kResolvedConePixels);
    glProgramUniform3fv(cull_.id(), cullBuckets_, kOrderBuckets, &orderBucketDirections()[0].x);
    glProgramUniform1i(cull_.id(), cullWholeTrees_, wholeTrees ? 1 : 0);
    // The same sizes in every step (a location of -1, a step without the uniform, is not sent).
    for (GLuint id : {cull_.id(), build_.id()}) {
        glProgramUniform1i(id, glGetUniformLocation(id, "uInstanceCount"), static_cast<GLint>(n));
        glProgramUniform1ui(id, glGetUniformLocation(id, "uGroupBits"), static_cast<GLuint>(groupBits_));
        glProgramUniform1i(id, glGetUniformLocation(id, "uPrototypeCount"), static_cast<GLint>(protos));
    }
}

GLintptr GpuLod::elementOffset(int section) const {
    return static_cast<GLintptr>(section) * static_cast<GLintptr>(world_.instances.size()) * kElementCommandBytes;
}
GLintptr GpuLod::proxyDispatchOffset() const { return DrawKeySort::kProxyDispatchOffset; }
GLuint GpuLod::dispatchArguments() const { return sort_->dispatchArguments(); }
int GpuLod::sortPasses() const { return sort_->dispatches(); }

GLintptr GpuLod::countOffset(LodProgramKind program) const {
    // lod/gpu_lod.glsl lodGroup: the program's.
    return static_cast<GLintptr>(static_cast<std::size_t>(program) * sizeof(std::uint32_t));
}

void GpuLod::run(const GpuLodFrame& f) {
    ++frame_;
    // CONIFER_GPU_LOD_TIMING=1: each step's time, with a glFinish after each (diagnosis only).
    static const bool timing = [] {
        const char* e = std::getenv("CONIFER_GPU_LOD_TIMING");
        return e && std::string(e) == "1";
    }();
    if (timing && frame_ == 1)
        std::fprintf(stderr, "gpu_lod: GL_ARB_indirect_parameters %s\n", indirectCount_ ? "yes" : "no (whole sections drawn)");
    auto t0 = std::chrono::steady_clock::now();
    auto lap = [&](const char* what) {
        if (!timing) return;
        glFinish();
        const auto t = std::chrono::steady_clock::now();
        std::fprintf(stderr, "gpu_lod: %s %.2f ms\n", what, std::chrono::duration<double, std::milli>(t - t0).count());
        t0 = t;
    };
    const std::size_t protos = world_.prototypes.size();
    // Per prototype: the frame's limits (the pixel angle follows the target and the field of view).
    for (std::size_t p = 0; p < protos; ++p) {
        const LodLimits lim = resolveLodLimits(*f.lod, world_.prototypes[p].model, f.pixelAngle);
        LodPrototypeGpu& g = prototypeData_[p];
        g.limits = {lim.lim1World, lim.lim2World, lim.lim3World, f.lodScale};
        g.limitsGiven.x = f.lod->lim1World > 0 ? 1u : 0u;
        g.limitsGiven.y = f.lod->lim2World > 0 ? 1u : 0u;
        g.limitsGiven.z = f.lod->lim3World > 0 ? 1u : 0u;
    }
    if (protos > 0)
        glNamedBufferSubData(prototypes_.id(), 0, static_cast<GLsizeiptr>(protos * sizeof(LodPrototypeGpu)), prototypeData_.data());
    const std::uint32_t zero = 0;
    glClearNamedBufferData(counters_.id(), GL_R32UI, GL_RED_INTEGER, GL_UNSIGNED_INT, &zero);
    glClearNamedBufferData(volumeCommands_.id(), GL_R32UI, GL_RED_INTEGER, GL_UNSIGNED_INT, &zero);
    const std::uint32_t ones = 0xffffffffu; // unused keys sort last
    glClearNamedBufferData(keys_.id(), GL_R32UI, GL_RED_INTEGER, GL_UNSIGNED_INT, &ones);
    if (!indirectCount_) {
        // Without the GPU-written counts each multi-draw runs over its whole section: the
        // commands past the group's draws must be empty.
        glClearNamedBufferData(elementCommands_.id(), GL_R32UI, GL_RED_INTEGER, GL_UNSIGNED_INT, &zero);
        glClearNamedBufferData(arrayCommands_.id(), GL_R32UI, GL_RED_INTEGER, GL_UNSIGNED_INT, &zero);
    }
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, kTreeInstanceBinding, f.instances);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, kTreeSphereBinding, spheres_.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, kTreePrototypeBinding, f.prototypes);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, kPrototypeBinding, prototypes_.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, kDrawKeyBinding, keys_.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, kDrawInfoBinding, drawInfo_.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, kCounterBinding, counters_.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, kLodDrawRecordBinding, records_.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, kElementCommandBinding, elementCommands_.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, kArrayCommandBinding, arrayCommands_.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, kVolumeCommandBinding, volumeCommands_.id());

    // 1. Cull, choose, key: one invocation per pair of keys.
    const GLuint cull = cull_.id();
    glProgramUniform4fv(cull, cullFrustum_, 6, &f.frustum.planes[0].x);
    glProgramUniform1i(cull, cullForced_, f.forcedLevel);
    glProgramUniform1d(cull, cullFadeBand_, f.lod->fadeBand);
    glProgramUniform1i(cull, cullSplat_, f.splatSubPixel && wholeTrees_ ? 1 : 0);
    lap("set-up (with the terrain and sky drawn before)");
    glUseProgram(cull);
    glDispatchCompute(groupsFor(static_cast<std::uint32_t>(world_.instances.size())), 1, 1);
    lap("cull");

    // 2. Sort: a radix sort of the slots (render::DrawKeySort), the same dispatches whatever
    // the number of trees seen; it leaves its result bound as build_draws' drawKeys.
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
    sort_->sort(keys_.id(), counters_.id());
    lap("sort");
    // 3. Records and commands.
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
    glProgramUniform1i(build_.id(), buildCulling_, f.clusterCulling ? 1 : 0);
    glProgramUniform1i(build_.id(), buildVolumeSlices_, f.volumesFrontToBack ? kTreeLayerSlices : 0);
    glUseProgram(build_.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, kSortDispatchBinding, sort_->dispatchArguments());
    glBindBuffer(GL_DISPATCH_INDIRECT_BUFFER, sort_->dispatchArguments());
    glDispatchComputeIndirect(DrawKeySort::kBuildDispatchOffset);
    glBindBuffer(GL_DISPATCH_INDIRECT_BUFFER, 0);
    glMemoryBarrier(GL_COMMAND_BARRIER_BIT | GL_SHADER_STORAGE_BARRIER_BIT | GL_BUFFER_UPDATE_BARRIER_BIT);
    glUseProgram(0);
    lap("build");

    // The counters: copied into the ring, read back kCounterFrames - 1 frames late (a copy that
    // old is done: render() has waited for each of those frames' timer queries), or now.
    const int ring = static_cast<int>(frame_ % kCounterFrames);
    glCopyNamedBufferSubData(counters_.id(), counterRing_[static_cast<std::size_t>(ring)].id(), 0, 0, counterWords_ * 4);
}

void GpuLod::collectCounts() {
    const int ring = static_cast<int>(frame_ % kCounterFrames);
    if (waitForCounts_) {
        readCounters(ring);
        counts_.frame = frame_;
    } else if (frame_ >= kCounterFrames) {
        readCounters(static_cast<int>((frame_ + 1) % kCounterFrames));
        counts_.frame = frame_ - (kCounterFrames - 1);
    }
}

std::vector<GpuLod::Draw> GpuLod::readDraws() const {
    std::uint32_t count = 0;
    glGetNamedBufferSubData(counters_.id(), (kLodPrograms + kStatDraws) * 4, 4, &count);
    std::vector<glm::uvec2> keys(count);
    std::vector<glm::uvec4> info(2 * world_.instances.size());
    if (count > 0)
        glGetNamedBufferSubData(sort_->result(keys_.id()), 0, static_cast<GLsizeiptr>(keys.size() * sizeof(glm::uvec2)),
                                keys.data());
    if (!info.empty())
        glGetNamedBufferSubData(drawInfo_.id(), 0, static_cast<GLsizeiptr>(info.size() * sizeof(glm::uvec4)), info.data());
    const std::uint32_t gb = static_cast<std::uint32_t>(groupBits_), idMask = (1u << (33 - gb)) - 1u;
    std::vector<Draw> out;
    for (const glm::uvec2& k : keys) {
        const std::uint32_t group = k.x >> (32 - gb);
        const glm::uvec4 d = info.at(k.y & idMask);
        Draw draw;
        draw.instance = d.x;
        draw.prototype = static_cast<std::uint32_t>(world_.instances.at(d.x).prototype);
        // lod/gpu_lod.glsl lodGroupProgram.
        draw.program = static_cast<LodProgramKind>(group);
        draw.fade = std::bit_cast<float>(d.y);
        draw.woodFade = std::bit_cast<float>(d.z);
        draw.wood = (d.w & 32u) != 0;
        out.push_back(draw);
    }
    return out;
}

void GpuLod::readCounters(int ring) {
    glGetNamedBufferSubData(counterRing_[static_cast<std::size_t>(ring)].id(), 0, counterWords_ * 4, counterData_.data());
    // lod/gpu_lod.glsl Counters.
    const std::size_t protos = counts_.woodDraws.size(), groups = kLodPrograms;
    for (int l = 0; l < 5; ++l) counts_.treesPerLevel[static_cast<std::size_t>(l)] = counterData_[groups + static_cast<std::size_t>(l)];
    counts_.fading = counterData_[groups + 5];
    counts_.culled = counterData_[groups + 6];
    counts_.crossing = counterData_[groups + 7];
    counts_.splats = counterData_[groups + kStatSplats];
    const auto wood = counterData_.begin() + static_cast<std::ptrdiff_t>(groups + kStatsCount);
    std::copy_n(wood, protos, counts_.woodDraws.begin());
    std::copy_n(wood + static_cast<std::ptrdiff_t>(protos), counts_.groupDraws.size(), counts_.groupDraws.begin());
    counts_.valid = true;
}

} // namespace conifer::render
