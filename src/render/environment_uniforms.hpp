#pragma once
// Per-frame uniforms of the sun shadows and the atmosphere, written into one uniform buffer
// (uniform binding 1) for the shader variants that read them (SHADOWS, ATMOSPHERE,
// SHADOW_CASTER). glsl/lib/environment.glsl declares the same block; the static_assert and
// the EnvironmentUniformsGl test keep the two layouts in step (std140).
#include "render/frame_uniforms.hpp"

#include <glm/mat4x4.hpp>
#include <glm/vec4.hpp>

namespace conifer::render {

constexpr unsigned kEnvironmentUniformBinding = 1;
// Texture units of the sun maps (glsl/lib/shadow.glsl): transmittance moments, relief depth.
constexpr unsigned kSunTransmittanceUnit = 8;
constexpr unsigned kSunDepthUnit = 12;

struct alignas(16) EnvironmentUniforms {
    glm::mat4 sunShadowMatrix[kMaxSuns]; // world -> (u, v, reversed depth), each in [0, 1]
    glm::vec4 sunShadowParams[kMaxSuns]; // x: has a map, y: texel side (m), z: depth range (m)
    glm::vec4 atmosphereColor;           // rgb in-scattered radiance, a: density at y = 0 (1/m)
    glm::vec4 atmosphereParams;          // x: height falloff (1/m)
};
static_assert(sizeof(EnvironmentUniforms) == kMaxSuns * 64 + kMaxSuns * 16 + 2 * 16,
              "EnvironmentUniforms must match glsl/lib/environment.glsl (std140)");

} // namespace conifer::render
