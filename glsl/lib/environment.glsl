// Per-frame uniforms of the sun shadows and the atmosphere; mirrors
// src/render/environment_uniforms.hpp (std140, uniform binding 1). Filled by the frame
// renderer only for scenes that use them; the shader variants that do not (SHADOWS 0,
// ATMOSPHERE 0) never read it.
#ifndef CONIFER_ENVIRONMENT_GLSL
#define CONIFER_ENVIRONMENT_GLSL

#include "lib/frame.glsl"

layout(std140, binding = 1) uniform EnvironmentUniforms {
    // World -> the sun's map: xy texture coordinates in [0, 1], z the reversed depth as the
    // map's depth buffer holds it (1 nearest the sun, 0 farthest).
    mat4 sunShadowMatrix[MAX_SUNS];
    // x: 1 when sun i has a map, y: texel side (m), z: depth range of the map (m), w: unused.
    vec4 sunShadowParams[MAX_SUNS];
    vec4 atmosphereColor;  // rgb in-scattered radiance at full extinction, a: density at y = 0 (1/m)
    vec4 atmosphereParams; // x: height falloff k (1/m)
} env;

#endif
