// What every pass writes from its premultiplied (radiance, coverage): the one place where
// the eye's view gets its aerial perspective and the sun's view its optical depth.
//   default:          the value as it is;
//   ATMOSPHERE 1:     faded with distance into the sky (lib/atmosphere.glsl);
//   SHADOW_CASTER 1:  the sun's view (render/shadow_pass.cpp): the moments
//                     (tau, tau z, tau z^2) of this fragment's optical depth tau = -ln(1 - alpha)
//                     at its depth z along the light, summed by additive blending (lib/shadow.glsl).
//                     A pass composites its layers over each other, prod (1 - alpha); the sum
//                     of their tau is the same product, in any order.
#ifndef CONIFER_FRAGMENT_OUT_GLSL
#define CONIFER_FRAGMENT_OUT_GLSL

#ifndef SHADOW_CASTER
#define SHADOW_CASTER 0
#endif

#include "lib/frame.glsl"
#include "lib/environment.glsl"
#include "lib/atmosphere.glsl"

// The world position of this fragment (its window position and depth).
vec3 fragmentPositionWorld() {
    vec2 ndc = 2.0 * gl_FragCoord.xy / frame.viewport.xy - 1.0;
    vec4 p = frame.inverseViewProjection * vec4(ndc, gl_FragCoord.z, 1.0);
    return p.xyz / p.w;
}

// For a fragment whose aerial perspective its vertex applied already (a level-2 sprite: one
// cone, one fog value): only the sun's view converts it.
vec4 finishFragmentFogged(vec4 premultiplied);

vec4 finishFragment(vec4 premultiplied) {
#if SHADOW_CASTER
    // Opaque surfaces (level 0's needles, wood) at 0.9999: tau 9.2, transmittance 1e-4.
    float alpha = clamp(premultiplied.a, 0.0, 0.9999);
    float tau = -log(1.0 - alpha);
    // The sun's map is orthographic: the window depth is linear in the depth along the light.
    // env.sunShadowParams[0].z carries the depth range of the map being rendered.
    float z = (0.5 - gl_FragCoord.z) * env.sunShadowParams[0].z;
    return vec4(tau, tau * z, tau * z * z, 0.0);
#elif ATMOSPHERE
    return aerialPerspective(premultiplied, fragmentPositionWorld());
#else
    return premultiplied;
#endif
}

vec4 finishFragmentFogged(vec4 premultiplied) {
#if SHADOW_CASTER
    return finishFragment(premultiplied);
#else
    return premultiplied;
#endif
}

#endif
