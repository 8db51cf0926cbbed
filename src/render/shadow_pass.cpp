#include "render/shadow_pass.hpp"

#include "render/lod.hpp"

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <glm/matrix.hpp>
#include <limits>

namespace conifer::render {

namespace {

// The level shaders take the sun's view for a perspective one from this far away: V is then
// the light direction to 1e-4 rad and a texel subtends texel / kSunEyeDistanceWorld.
constexpr float kSunEyeDistanceWorld = 1e5f;

// Matrix with the given rows (world -> clip).
glm::mat4 fromRows(glm::vec4 r0, glm::vec4 r1, glm::vec4 r2, glm::vec4 r3) {
    glm::mat4 m;
    for (int c = 0; c < 4; ++c) {
        m[c][0] = r0[c];
        m[c][1] = r1[c];
        m[c][2] = r2[c];
        m[c][3] = r3[c];
    }
    return m;
}

void setupTexture(const gl::Texture2D& t, GLenum format, int resolution) {
    glTextureStorage2D(t.id(), 1, format, resolution, resolution);
    glTextureParameteri(t.id(), GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    glTextureParameteri(t.id(), GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glTextureParameteri(t.id(), GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTextureParameteri(t.id(), GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
}

} // namespace

WorldBounds worldBounds(const world::World& world) {
    WorldBounds b{glm::vec3(std::numeric_limits<float>::max()), glm::vec3(-std::numeric_limits<float>::max())};
    for (const glm::vec3& p : world.terrain.mesh().positions) {
        b.min = glm::min(b.min, p);
        b.max = glm::max(b.max, p);
    }
    for (const forest::TreeInstance& t : world.instances) {
        const forest::TreeModel& m = world.prototypes[t.prototype].model;
        const glm::vec3 c = treePointToWorld(t, glm::vec3(m.sphereCentre));
        const float r = t.scale * static_cast<float>(m.sphereRadiusWorld);
        b.min = glm::min(b.min, c - glm::vec3(r));
        b.max = glm::max(b.max, c + glm::vec3(r));
    }
    if (!(b.min.x <= b.max.x)) b = {glm::vec3(-1), glm::vec3(1)}; // nothing at all
    return b;
}

SunShadowFrame sunShadowFrame(glm::vec3 dirToLight, const WorldBounds& bounds, int resolution) {
    const glm::vec3 L = glm::normalize(dirToLight);
    // Right and up continuous in L away from the vertical (a sun straight overhead uses -Z).
    const glm::vec3 helper = std::abs(L.y) > 0.999f ? glm::vec3(0, 0, -1) : glm::vec3(0, 1, 0);
    const glm::vec3 right = glm::normalize(glm::cross(helper, L));
    const glm::vec3 up = glm::cross(L, right);
    glm::vec3 lo(std::numeric_limits<float>::max()), hi(-std::numeric_limits<float>::max());
    for (int i = 0; i < 8; ++i) {
        const glm::vec3 c((i & 1) ? bounds.max.x : bounds.min.x, (i & 2) ? bounds.max.y : bounds.min.y,
                          (i & 4) ? bounds.max.z : bounds.min.z);
        const glm::vec3 q(glm::dot(c, right), glm::dot(c, up), glm::dot(c, L));
        lo = glm::min(lo, q);
        hi = glm::max(hi, q);
    }
    // A square map (one texel size both ways), a texel of margin, the origin on whole texels.
    // Its side is the box's diagonal, which holds the box's projection from any sun: the texel
    // does not change as the sun moves, nor does the level each tree casts with (a texel that
    // followed the projected extent moved trees across a level limit during a sun sweep).
    const float side = std::max(glm::length(bounds.max - bounds.min), 1e-3f);
    const float texel = side / static_cast<float>(resolution - 2);
    const float x0 = (std::floor(lo.x / texel) - 1.0f) * texel;
    const float y0 = (std::floor(lo.y / texel) - 1.0f) * texel;
    const float w = texel * static_cast<float>(resolution);
    // Depth: a metre of margin each side; reversed, 1 nearest the sun (a = hi.z).
    const float a0 = lo.z - 1.0f, a1 = hi.z + 1.0f;
    const float range = a1 - a0;
    SunShadowFrame f;
    f.viewProjection = fromRows(glm::vec4(2.0f * right / w, -2.0f * x0 / w - 1.0f),
                                glm::vec4(2.0f * up / w, -2.0f * y0 / w - 1.0f),
                                glm::vec4(L / range, -a0 / range), glm::vec4(0, 0, 0, 1));
    f.worldToMap = fromRows(glm::vec4(right / w, -x0 / w), glm::vec4(up / w, -y0 / w),
                            glm::vec4(L / range, -a0 / range), glm::vec4(0, 0, 0, 1));
    const glm::vec3 centre = 0.5f * (bounds.min + bounds.max);
    f.eyeWorld = centre + L * kSunEyeDistanceWorld;
    f.pixelAngle = texel / kSunEyeDistanceWorld;
    f.texelWorld = texel;
    f.depthRangeWorld = range;
    return f;
}

ShadowPass::ShadowPass(const gl::ShaderLibrary& shaders, const world::World& world, bool twigSelfShadowing,
                       NeedleTableCache& tables)
    : shaders_(shaders), world_(world), twigSelfShadowing_(twigSelfShadowing), tables_(tables),
      bounds_(worldBounds(world)),
      terrain_(shaders, world.terrain, PassVariant{false, false, true}),
      frameUniforms_(gl::dynamicBuffer(sizeof(FrameUniforms))),
      casterEnvironment_(gl::dynamicBuffer(sizeof(EnvironmentUniforms))) {
    suns_.resize(kMaxSuns);
    draws_.reserve(2 * world.instances.size());
}

ShadowPass::~ShadowPass() = default;

void ShadowPass::update(const scene::Lights& lights, const scene::LodSettings& lod, EnvironmentUniforms& env) {
    mapsRendered_ = 0;
    for (int i = 0; i < kMaxSuns; ++i) {
        SunMap& map = suns_[static_cast<std::size_t>(i)];
        const bool wanted = i < static_cast<int>(lights.suns.size()) && lights.suns[static_cast<std::size_t>(i)].shadows.enabled;
        env.sunShadowParams[i] = glm::vec4(0);
        if (!wanted) {
            map.enabled = false;
            continue;
        }
        const scene::SunLight& sun = lights.suns[static_cast<std::size_t>(i)];
        const bool same = map.enabled && map.resolution == sun.shadows.resolution && map.dirToLight == sun.dirToLight &&
                          map.lod.level == lod.level && map.lod.lim1World == lod.lim1World &&
                          map.lod.lim2World == lod.lim2World && map.lod.fadeBand == lod.fadeBand;
        if (!same) {
            if (map.resolution != sun.shadows.resolution || !map.fbo) {
                map.resolution = sun.shadows.resolution;
                map.moments = gl::Texture2D::create();
                map.depth = gl::Texture2D::create();
                map.fbo = gl::Framebuffer::create();
                setupTexture(map.moments, GL_RGBA32F, map.resolution);
                setupTexture(map.depth, GL_DEPTH_COMPONENT32F, map.resolution);
                // Hardware 2x2 filtered comparison: lit where the receiver is at least as near the sun.
                glTextureParameteri(map.depth.id(), GL_TEXTURE_COMPARE_MODE, GL_COMPARE_REF_TO_TEXTURE);
                glTextureParameteri(map.depth.id(), GL_TEXTURE_COMPARE_FUNC, GL_GEQUAL);
                glNamedFramebufferTexture(map.fbo.id(), GL_COLOR_ATTACHMENT0, map.moments.id(), 0);
                glNamedFramebufferTexture(map.fbo.id(), GL_DEPTH_ATTACHMENT, map.depth.id(), 0);
            }
            map.enabled = true;
            map.dirToLight = sun.dirToLight;
            map.lod = lod;
            map.frame = sunShadowFrame(sun.dirToLight, bounds_, map.resolution);
            render(map, lod);
            ++mapsRendered_;
        }
        env.sunShadowMatrix[i] = map.frame.worldToMap;
        env.sunShadowParams[i] = glm::vec4(1, map.frame.texelWorld, map.frame.depthRangeWorld, 0);
    }
}

void ShadowPass::prepare(const scene::LodSettings& lod) {
    if (world_.instances.empty()) return;
    const int level = parseLodLevel(lod.level, "lod.level");
    // Level 4 casts through its own volume (glsl/lod/tree_volume.frag, SHADOW_CASTER), whose
    // tables are built only where the sun's view may choose it (auto, or forced).
    const bool wholeTrees = level == kLodLevelAuto || level == 4;
    // Level 1's needle strips likewise, only where level 1 may be chosen.
    const bool needleStrips = level == kLodLevelAuto || level == 1;
    if (level == 0) {
        if (!level0_) level0_ = std::make_unique<TreePass>(shaders_, world_, PassVariant{false, false, true});
    } else if (!levels_ || (wholeTrees && !levels_->hasTreeVolumes()) || (needleStrips && !levels_->hasNeedleStrips())) {
        levels_ = std::make_unique<LodPass>(shaders_, world_, twigSelfShadowing_, tables_, PassVariant{false, false, true},
                                            wholeTrees, needleStrips);
    }
}

void ShadowPass::bind() const {
    for (int i = 0; i < kMaxSuns; ++i) {
        const SunMap& map = suns_[static_cast<std::size_t>(i)];
        if (!map.enabled) continue;
        glBindTextureUnit(kSunTransmittanceUnit + static_cast<unsigned>(i), map.moments.id());
        glBindTextureUnit(kSunDepthUnit + static_cast<unsigned>(i), map.depth.id());
    }
}

void ShadowPass::render(SunMap& map, const scene::LodSettings& lod) {
    const SunShadowFrame& f = map.frame;
    FrameUniforms u{};
    u.viewProjection = f.viewProjection;
    u.inverseViewProjection = glm::inverse(f.viewProjection);
    u.eyeWorld = glm::vec4(f.eyeWorld, 1);
    // No suns and no sky: the level shaders then compute only their opacity.
    u.viewport = {static_cast<float>(map.resolution), static_cast<float>(map.resolution), f.pixelAngle,
                  0.5f * f.texelWorld * static_cast<float>(map.resolution) / kSunEyeDistanceWorld};
    u.counts = {0, 0, 0, 0};
    glNamedBufferSubData(frameUniforms_.id(), 0, sizeof u, &u);
    glBindBufferBase(GL_UNIFORM_BUFFER, kFrameUniformBinding, frameUniforms_.id());
    EnvironmentUniforms e{};
    e.sunShadowParams[0] = glm::vec4(1, f.texelWorld, f.depthRangeWorld, 0); // the casters' depth scale
    glNamedBufferSubData(casterEnvironment_.id(), 0, sizeof e, &e);
    glBindBufferBase(GL_UNIFORM_BUFFER, kEnvironmentUniformBinding, casterEnvironment_.id());

    glBindFramebuffer(GL_FRAMEBUFFER, map.fbo.id());
    glViewport(0, 0, map.resolution, map.resolution);
    glClipControl(GL_LOWER_LEFT, GL_ZERO_TO_ONE);
    const float zero[4] = {0, 0, 0, 0};
    glClearNamedFramebufferfv(map.fbo.id(), GL_COLOR, 0, zero);
    const float farDepth = 0.0f; // reversed Z
    glClearNamedFramebufferfv(map.fbo.id(), GL_DEPTH, 0, &farDepth);
    glDisable(GL_CULL_FACE);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_GREATER);

    // The relief: depth only.
    glDisable(GL_BLEND);
    glDepthMask(GL_TRUE);
    glColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
    terrain_.draw();
    glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);

    // The trees: every fragment's optical-depth moments summed, tested against the relief.
    glEnable(GL_BLEND);
    glBlendEquation(GL_FUNC_ADD);
    glBlendFunc(GL_ONE, GL_ONE);
    glDepthMask(GL_FALSE);
    drawTrees(f, lod);
    glDisable(GL_BLEND);
    glDepthMask(GL_TRUE);
}

void ShadowPass::drawTrees(const SunShadowFrame& f, const scene::LodSettings& lod) {
    if (world_.instances.empty()) return;
    const int level = parseLodLevel(lod.level, "lod.level");
    prepare(lod);
    if (level == 0) {
        level0_->draw();
        return;
    }
    draws_.clear();
    // Per prototype once (it walks the prototype's twigs), not per tree (frame_renderer.cpp).
    prototypeLimits_.clear();
    for (const world::Prototype& p : world_.prototypes)
        prototypeLimits_.push_back(resolveLodLimits(lod, p.model, f.pixelAngle));
    for (std::uint32_t i = 0; i < world_.instances.size(); ++i) {
        const forest::TreeInstance& t = world_.instances[i];
        if (level > 0) {
            draws_.push_back({i, level, 1.0f, true, false});
            continue;
        }
        // As the eye's choice (frame_renderer.cpp), from the texel: the same distance for all.
        const LodLimits lim = treeLodLimits(prototypeLimits_[t.prototype], lod, t.scale, 1.0);
        const LodChoice choice = chooseLevel(kSunEyeDistanceWorld, lim, lod.fadeBand);
        if (choice.weightFar > 0 && choice.farLevel != choice.nearLevel) {
            draws_.push_back({i, choice.farLevel, choice.weightFar, true, false});
            // Level 4's volume holds its own wood: the nearer level then draws its wood faded.
            const bool nearWood = choice.farLevel == 4;
            draws_.push_back({i, choice.nearLevel, 1.0f - choice.weightFar, nearWood, false, nearWood ? 1.0f - choice.weightFar : 1.0f});
        } else {
            draws_.push_back({i, choice.nearLevel, 1.0f, true, false});
        }
    }
    levels_->draw(draws_, f.eyeWorld, frustumOf(f.viewProjection), f.pixelAngle);
}

} // namespace conifer::render
