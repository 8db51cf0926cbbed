// Sun shadows (README, Shadows; docs/shadows.md): the light reaching a point from sun i,
// through the trees' own analytic opacity and behind the relief.
//
// Each shadowed sun has two maps, rendered from the sun by render/shadow_pass.cpp with the
// same level programs as the eye's view (SHADOW_CASTER variants, lib/fragment_out.glsl):
//   - the relief's depth (opaque; reversed Z, compared with hardware 2x2 filtering);
//   - the trees' transmittance as three moments per texel of the optical depths
//     tau = -ln(1 - alpha) that the casters' fragments lay along the texel's light ray,
//     (sum tau, sum tau z, sum tau z^2), z their depth along the light (m). A texel's
//     transmittance to depth z is exp(-sum tau * F(z)), F the fraction of the optical depth
//     in front of z. The medium is taken as uniform between mu -+ sqrt(3) sigma (the mean
//     and standard deviation of the casters' depths, which a uniform slab reproduces), so F
//     rises linearly through the crown: the inside of a crown and its far side get darker,
//     the ground under it gets the whole tree's exp(-sum tau) = prod (1 - alpha), exactly
//     what the levels composite for the eye. Each texel's moments are exact sums (additive blending),
//     variance shadow maps) and the lookup is bilinear in the transmittance, so the shadow is
//     soft and moves smoothly with the sun.
// SHADOWS 0 (scenes without shadows): sunVisibility() is the constant 1 and nothing is read.
#ifndef CONIFER_SHADOW_GLSL
#define CONIFER_SHADOW_GLSL

#ifndef SHADOWS
#define SHADOWS 0
#endif

#include "lib/environment.glsl"

#if SHADOWS
layout(binding = 8) uniform sampler2D uSunTransmittance[MAX_SUNS]; // units 8..11: the moments
layout(binding = 12) uniform sampler2DShadow uSunDepth[MAX_SUNS];  // units 12..15: the relief

// Depth along the light (m) of a map position whose reversed depth is z01, centred on the
// map's mid-depth (moments stay small: float keeps the variance of a 5 m crown to 1e-3 m^2).
float shadowDepthWorld(float z01, float rangeWorld) { return (0.5 - z01) * rangeWorld; }

// exp(-tau F(z)) from a texel's moments m = (sum tau, sum tau z, sum tau z^2) at receiver
// depth z (m); halfWidthMin keeps a single layer (sigma = 0) a slab of that half width.
float transmittanceFromMoments(vec3 m, float z, float halfWidthMin) {
    if (!(m.x > 1e-6)) return 1.0;
    float mu = m.y / m.x;
    float variance = max(m.z / m.x - mu * mu, 0.0);
    float halfWidth = max(sqrt(3.0 * variance), halfWidthMin);
    float f = clamp((z - (mu - halfWidth)) / (2.0 * halfWidth), 0.0, 1.0);
    return exp(-m.x * f);
}

// The trees' transmittance towards sun i at map position s (u, v, reversed depth). Bilinear
// in the transmittance, not in the moments: exp() of interpolated optical depth would widen
// an opaque texel's shadow over its neighbours (level 0's needles are opaque).
float sunTreeTransmittanceIn(sampler2D map, int i, vec3 s) {
    vec4 params = env.sunShadowParams[i];
    float texel = params.y;
    float z = shadowDepthWorld(s.z, params.z) - texel; // one min half width towards the sun
    ivec2 size = textureSize(map, 0);
    vec2 x = s.xy * vec2(size) - 0.5;
    ivec2 i0 = ivec2(floor(x));
    vec2 f = x - vec2(i0);
    ivec2 lo = clamp(i0, ivec2(0), size - 1), hi = clamp(i0 + 1, ivec2(0), size - 1);
    // The four texels around s (as textureGather's order: (i0, j1), (i1, j1), (i1, j0), (i0, j0)).
    vec4 t;
    t.x = transmittanceFromMoments(texelFetch(map, ivec2(lo.x, hi.y), 0).xyz, z, texel);
    t.y = transmittanceFromMoments(texelFetch(map, ivec2(hi.x, hi.y), 0).xyz, z, texel);
    t.z = transmittanceFromMoments(texelFetch(map, ivec2(hi.x, lo.y), 0).xyz, z, texel);
    t.w = transmittanceFromMoments(texelFetch(map, ivec2(lo.x, lo.y), 0).xyz, z, texel);
    return mix(mix(t.w, t.z, f.x), mix(t.x, t.y, f.x), f.y);
}

// Map position of world point P for sun i, moved off the receiving surface: along its unit
// normal N (zero for a proxy without one: needles, cones, twigs) by up to 1.5 texels where it
// turns from the sun, and half a texel towards the sun (no acne, no detached shadows).
vec3 sunShadowPosition(int i, vec3 P, vec3 N) {
    vec3 L = frame.sunDirToLight[i].xyz;
    float texel = env.sunShadowParams[i].y;
    vec3 offset = dot(N, N) > 0.0 ? N * (1.5 * texel * clamp(1.0 - dot(N, L), 0.0, 1.0)) + L * (0.5 * texel)
                                  : L * texel;
    return (env.sunShadowMatrix[i] * vec4(P + offset, 1.0)).xyz;
}

// Visibility of sun i from world point P of unit normal N (or zero): relief times trees.
float sunShadowIn(sampler2D moments, sampler2DShadow relief, int i, vec3 P, vec3 N) {
    if (env.sunShadowParams[i].x < 0.5) return 1.0;
    vec3 s = sunShadowPosition(i, P, N);
    if (any(lessThan(s.xy, vec2(0.0))) || any(greaterThan(s.xy, vec2(1.0)))) return 1.0; // outside: unshadowed
    return texture(relief, s) * sunTreeTransmittanceIn(moments, i, s);
}

// The suns with a map are a compile-time set (SHADOW_SUNS, a bit per sun, set by the
// renderer): each is looked up with constant sampler indices, the others cost nothing (a
// sampler array indexed by the loop's sun number ran llvmpipe's slow dynamic-sampler path).
#ifndef SHADOW_SUNS
#define SHADOW_SUNS 1
#endif
vec4 sunVisibility(vec3 P, vec3 N) {
    vec4 v = vec4(1.0);
#if (SHADOW_SUNS & 1) != 0
    if (frame.counts.x > 0) v.x = sunShadowIn(uSunTransmittance[0], uSunDepth[0], 0, P, N);
#endif
#if (SHADOW_SUNS & 2) != 0
    if (frame.counts.x > 1) v.y = sunShadowIn(uSunTransmittance[1], uSunDepth[1], 1, P, N);
#endif
#if (SHADOW_SUNS & 4) != 0
    if (frame.counts.x > 2) v.z = sunShadowIn(uSunTransmittance[2], uSunDepth[2], 2, P, N);
#endif
#if (SHADOW_SUNS & 8) != 0
    if (frame.counts.x > 3) v.w = sunShadowIn(uSunTransmittance[3], uSunDepth[3], 3, P, N);
#endif
    return v;
}
#else
vec4 sunVisibility(vec3 P, vec3 N) { return vec4(1.0); }
#endif

#endif
