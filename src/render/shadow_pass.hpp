#pragma once
// Sun shadows (README, Shadows; docs/shadows.md): for each sun with `shadows`, a map of the
// relief's depth and of the trees' transmittance seen from the sun, read by every pass of the
// eye's view through glsl/lib/shadow.glsl.
//
// The map is the sun's orthographic view of the whole world (terrain and trees' bounds), its
// origin snapped to whole texels, so it does not depend on the camera: it is rendered when
// the sun, its resolution or the level settings change, and reused by every frame after
// (stable while the camera moves, nothing to pay per frame but the lookups).
// The trees are drawn into it by the very level programs of the eye's view, built as
// SHADOW_CASTER variants (glsl/lib/fragment_out.glsl): each fragment adds the moments of its
// optical depth -ln(1 - alpha), so a tree casts the shadow of the opacity its level shows the
// eye. The level of each tree is chosen as for the eye, from the map's texel instead of the
// pixel (seed §4.1.4's limits; a forced level is used as it is, level 0 the explicit needles).
// A new level (e.g. level 4) plugs in by drawing its proxies in its pass's SHADOW_CASTER
// variant, through finishFragment(): nothing here changes but the dispatch in drawTrees().
#include <memory>
#include <vector>

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

#include "gl/objects.hpp"
#include "gl/shader_library.hpp"
#include "render/environment_uniforms.hpp"
#include "render/lod_pass.hpp"
#include "render/terrain_pass.hpp"
#include "render/tree_pass.hpp"
#include "scene/scene.hpp"
#include "world/world.hpp"

namespace conifer::render {

struct WorldBounds {
    glm::vec3 min{0}, max{0};
};
// The terrain's and every tree's bounding spheres' box.
WorldBounds worldBounds(const world::World& world);

// The sun's orthographic view of `bounds` at `resolution` texels a side.
struct SunShadowFrame {
    glm::mat4 viewProjection;   // world -> clip (x, y in [-1, 1], reversed depth z in [0, 1])
    glm::mat4 worldToMap;       // world -> (u, v, reversed depth) in [0, 1]
    glm::vec3 eyeWorld;         // a point far towards the sun: the level shaders' "eye"
    float pixelAngle = 0;       // texel / distance of that eye: the level shaders' pixel angle
    float texelWorld = 0;       // side of a texel (m)
    float depthRangeWorld = 0;  // extent of the map along the light (m)
};
// Right and up of the light's frame are continuous in the sun's direction, the map's side is
// the box's diagonal (one texel size for every sun) and its origin a whole number of texels
// in that frame, so a small change of the sun moves the shadow by a small amount (no texel
// crawl, no change of the casters' levels).
SunShadowFrame sunShadowFrame(glm::vec3 dirToLight, const WorldBounds& bounds, int resolution);

class ShadowPass {
public:
    // `tables`: the renderer's start-up tables (render/table_cache.hpp), shared with its levels.
    ShadowPass(const gl::ShaderLibrary& shaders, const world::World& world, bool twigSelfShadowing,
               NeedleTableCache& tables);
    ~ShadowPass();

    // Renders the maps of the suns that ask for shadows (the first kMaxSuns) when the sun, its
    // resolution or `lod` changed since the last call; writes their matrices into `env`.
    // Leaves the sun's frame uniforms bound at binding 0 when it rendered (the caller binds
    // its own after) and blending off, depth writes on, the colour mask on.
    void update(const scene::Lights& lights, const scene::LodSettings& lod, EnvironmentUniforms& env);
    // Builds the casters' level passes that `lod` needs (shaders, per-prototype tables), so
    // that the first frame does not pay for them; update() builds them otherwise.
    void prepare(const scene::LodSettings& lod);
    // Binds the maps to the receivers' texture units (kSunTransmittanceUnit + i, kSunDepthUnit + i).
    void bind() const;
    int mapsRendered() const { return mapsRendered_; } // by the last update()
    const SunShadowFrame& frame(int sun) const { return suns_[static_cast<std::size_t>(sun)].frame; }

private:
    struct SunMap {
        bool enabled = false;
        int resolution = 0;
        glm::vec3 dirToLight{0};
        scene::LodSettings lod;
        SunShadowFrame frame;
        gl::Texture2D moments, depth;
        gl::Framebuffer fbo;
    };
    void render(SunMap& map, const scene::LodSettings& lod);
    void drawTrees(const SunShadowFrame& f, const scene::LodSettings& lod);

    const gl::ShaderLibrary& shaders_;
    const world::World& world_;
    bool twigSelfShadowing_;
    NeedleTableCache& tables_;
    WorldBounds bounds_;
    TerrainPass terrain_;
    std::unique_ptr<TreePass> level0_;   // built when a map needs level 0
    std::unique_ptr<LodPass> levels_;    // built when a map needs levels 1-3
    gl::Buffer frameUniforms_, casterEnvironment_;
    std::vector<LodTreeDraw> draws_;
    std::vector<LodLimits> prototypeLimits_; // resolveLodLimits per prototype, this map's texel
    std::vector<SunMap> suns_;
    int mapsRendered_ = 0;
};

} // namespace conifer::render
