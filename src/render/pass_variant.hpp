#pragma once
// Which shader variants a pass is built with: the sun shadows, the atmosphere, or the sun's
// own view (the shadow casters), and the sky's occlusion by the crowns. A scene without shadows or atmosphere gets the variants
// without them, which compile to the shaders as they were (nothing sampled, nothing added).
#include <map>
#include <string>

#include "scene/scene.hpp"

namespace conifer::render {

struct PassVariant {
    bool shadows = false;      // SHADOWS: the passes read the sun maps (glsl/lib/shadow.glsl)
    bool atmosphere = false;   // ATMOSPHERE: aerial perspective (glsl/lib/atmosphere.glsl)
    bool shadowCaster = false; // SHADOW_CASTER: the sun's view (glsl/lib/fragment_out.glsl)
    int shadowSuns = 0;        // SHADOW_SUNS: a bit per sun that has a map (with `shadows`)
    bool skyOcclusion = false; // SKY_OCCLUSION: the sky term occluded by the crown (glsl/lib/sky_occlusion.glsl)
    bool operator==(const PassVariant&) const = default;

    std::map<std::string, std::string> defines() const {
        return {{"SHADOWS", shadows ? "1" : "0"},
                {"ATMOSPHERE", atmosphere ? "1" : "0"},
                {"SHADOW_CASTER", shadowCaster ? "1" : "0"},
                {"SHADOW_SUNS", std::to_string(shadowSuns)},
                {"SKY_OCCLUSION", skyOcclusion ? "1" : "0"}};
    }
    // `base` with this variant's defines added.
    std::map<std::string, std::string> defines(std::map<std::string, std::string> base) const {
        for (auto& [k, v] : defines()) base[k] = v;
        return base;
    }
};

// The eye's variant of a scene: shadows when one of its first kMaxSuns suns asks for them.
inline PassVariant sceneVariant(const scene::Scene& scene, int maxSuns) {
    PassVariant v;
    for (int i = 0; i < maxSuns && i < static_cast<int>(scene.lights.suns.size()); ++i)
        if (scene.lights.suns[static_cast<std::size_t>(i)].shadows.enabled) v.shadowSuns |= 1 << i;
    v.shadows = v.shadowSuns != 0;
    v.atmosphere = scene.atmosphere.enabled;
    v.skyOcclusion = scene.lights.skyOcclusion && !scene.prototypes.empty();
    return v;
}

} // namespace conifer::render
