// Phong shading of the tree surfaces (level 0, the explicit ground truth), in the units of
// glsl/terrain.frag: a sun's sunRadiance is the irradiance E on a surface facing it, and the
// sky is a uniform radiance skyAmbient over the upper hemisphere.
//
// Per sun, the radiance leaving a point of normal N towards the eye (unit V) is
//     E · ( kd/π · max(N·L, 0) + ks · max(N·H, 0)^n ),   H = normalize(L + V),
// with the specular term unnormalised (ks is the peak reflectance ratio, not an energy
// fraction) and cut by I(N·L > 0). This is the exact integrand that seed Eq 1 (diffuse) and
// Eq 3 (specular) average over a needle's cylinder, so level 1 can be measured against it.
// The sky adds kd · skyAmbient · (1 + N.y)/2: a Lambert surface under a uniform upper
// hemisphere with no occlusion (irradiance π·L·(1 + N.y)/2 times kd/π), the terrain's form;
// The sky's visibility from the point through the crown (lib/sky_occlusion.glsl, 1 without
// `lights.sky.occlusion`) scales it, as it scales every level's sky term.
#ifndef CONIFER_PHONG_GLSL
#define CONIFER_PHONG_GLSL

#include "lib/frame.glsl"

const float PHONG_INV_PI = 0.318309886183791;

// Radiance towards the eye of a surface point with unit normal N, unit dirToEye V; sun i's
// light times sunVisible[i] (its shadow, lib/shadow.glsl: 1 without shadows), the sky's
// times skyVisible (lib/sky_occlusion.glsl: 1 without occlusion).
vec3 phongRadiance(vec3 N, vec3 V, vec3 kd, vec3 ks, float shininess, vec4 sunVisible, float skyVisible) {
    vec3 radiance = kd * frame.skyAmbient.rgb * (0.5 + 0.5 * N.y) * skyVisible;
    for (int i = 0; i < frame.counts.x; ++i) {
        vec3 L = frame.sunDirToLight[i].xyz;
        float nl = dot(N, L);
        if (nl <= 0.0) continue;
        vec3 H = normalize(L + V);
        float nh = max(dot(N, H), 0.0);
        radiance += sunVisible[i] * frame.sunRadiance[i].rgb * (kd * PHONG_INV_PI * nl + ks * pow(nh, shininess));
    }
    return radiance;
}

#endif
