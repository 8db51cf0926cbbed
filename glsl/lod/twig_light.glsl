// Level 3's light, shared by lod/strip.vert (a twig narrower than a pixel: one evaluation per
// vertex, as its width average does not change along the strip) and lod/twig_strip.frag (a
// resolved twig: one chord per fragment).
//   radiance = sum_suns E (kd/pi diffuse + ks specular) + kd skyAmbient <(1 + N.y)/2> opacity
// (twigShade's light is per screen area, i.e. premultiplied by its opacity).
#ifndef CONIFER_LOD_TWIG_LIGHT_GLSL
#define CONIFER_LOD_TWIG_LIGHT_GLSL

#include "lib/frame.glsl"
#include "lib/phong.glsl"
#include "lib/lod_shading.glsl"
#include "lib/shadow.glsl"
// No shadowing between needles unless the scene asks for it (lod.twig_self_shadowing, set by
// render/lod_pass): level 0's explicit needles and level 2's cones have none, and with it
// level 3 was 15-30 % darker per covered area than level 0 on the whole tree
// (tests/lod/test_lod_tree_error, docs/lod-accuracy.md).
#ifndef TWIG_SELF_SHADOWING
#define TWIG_SELF_SHADOWING 0
#endif
// lod/twig_table.glsl includes lib/twig.glsl with the table (TWIG_VISIBILITY_TABLE).
#include "lod/twig_table.glsl"
#include "lod/lod_overlap.glsl"

#ifndef uDiffuse // lod/lod_prototype.glsl: the prototype's record
uniform vec3 uDiffuse;
uniform vec3 uSpecular;
uniform float uShininess;
uniform vec4 uNeedles; // N, r, l (tree space), phi (rad)
#endif

#if !TWIG_SELF_SHADOWING
// A resolved twig's chords: the medium's chord profile across the width (twigChordOpacity,
// within 5.3 % per chord of the explicit needles, docs/twig.md) with its optical depth scaled
// by k, 1 - (1 - a(u))^k (Beer-Lambert in the number of needles), k such that the width average
// is meanOpacity. The width average by 8-point Gauss-Legendre in x = sin(pi/2 t^3) as
// twigShadeWidthAveragedNodes: within 0.6 % of the exact mean of 1 - e^(-k tau(u)) for the
// medium's profile at every k, where 4 points were up to 8 % under (docs/lod.md). Scaling the
// opacity itself (a(u) k, at most 1) lost what the dense middle chords could not take.
float lodTwigChordDepthScale(vec3 V, vec3 axis, TwigParams p, float meanOpacity) {
    float depth[8], weight[8];
    for (int i = 0; i < 8; ++i) {
        float x, wt;
        gaussLegendreNode(8, (i < 4) ? 3 - i : i - 4, x, wt);
        float t = (i < 4) ? -x : x;
        float psi = 0.5 * TWIG_PI * t * t * t;
        weight[i] = 0.5 * wt * cos(psi) * 1.5 * TWIG_PI * t * t;
        depth[i] = -log(max(1.0 - twigChordOpacity(V, axis, sin(psi), p), 1e-6));
    }
    // The mean m(k) = sum w (1 - e^(-k tau)) rises and is concave in k: after the first step
    // Newton's iterates approach the root from below (start: the medium's own k = 1).
    float target = clamp(meanOpacity, 0.0, 0.999);
    float k = 1.0;
    for (int it = 0; it < 12; ++it) {
        float m = 0.0, dm = 0.0;
        for (int i = 0; i < 8; ++i) {
            float e = exp(-k * depth[i]);
            m += weight[i] * (1.0 - e);
            dm += weight[i] * depth[i] * e;
        }
        k = max(k + (target - m) / max(dm, 1e-12), 0.0);
    }
    return k;
}

// The opacity of the chord at `across` (of R) with its depth scaled by depthScale.
float lodTwigChordOpacity(vec3 V, vec3 axis, float across, TwigParams p, float depthScale) {
    float a = twigChordOpacity(V, axis, clamp(across, -1.0, 1.0), p);
    return 1.0 - pow(max(1.0 - a, 1e-6), depthScale);
}
#endif

// The twig's premultiplied light (rgb) and opacity (a) seen along V: on the chord at offset
// `across` (in [-1, 1] of R) when resolved, else averaged over the width; sun i's light times
// sunVisible[i] (lib/shadow.glsl), the sky's times skyVisible (lib/sky_occlusion.glsl).
// Without self-shadowing (the default, as levels 0-2) the light is the tabulated twig's
// (lib/twig.glsl twigShadeVisible, lod/twig_table.glsl: measured against the explicit needles
// in tests/twig, docs/twig.md), the same mean per covered area on every chord of a resolved
// twig. With it, the needle-normalised medium with shadow rays (twigShade).
// resolvedDepthScale (resolved, without self-shadowing): the chords' depth scale k,
// lodTwigResolvedDepthScale (lod/strip.vert); unused elsewhere.
vec4 lodTwigLight(vec3 V, vec3 axis, float across, bool resolved, float resolvedDepthScale, float scale,
                  float coneSpacingWorld, vec3 kd, vec4 sunVisible, float skyVisible) {
    TwigParams p = twigParams(uNeedles.x, uNeedles.y * scale, uNeedles.z * scale, uNeedles.w, coneSpacingWorld,
                              uShininess);
    vec3 radiance = vec3(0.0);
#if !TWIG_SELF_SHADOWING
    TwigVisibility vis = twigVisibility(dot(V, axis), p.coneSpacing / p.needleLength,
                                         1.0 + 2.0 * p.needleRadius / p.twigRadius);
    float opacity = resolved ? lodTwigChordOpacity(V, axis, across, p, resolvedDepthScale) : vis.opacity;
    float lightScale = opacity / max(vis.opacity, 1e-6); // the light per covered area is the table's
    for (int i = 0; i < frame.counts.x; ++i) {
        TwigShading t = twigShadeVisible(frame.sunDirToLight[i].xyz, V, axis, p, vis);
        vec3 reflected = kd * (PHONG_INV_PI * t.diffuse);
#if LOD_SPECULAR
        reflected += uSpecular * t.specular;
#endif
        radiance += sunVisible[i] * frame.sunRadiance[i].rgb * reflected * lightScale;
    }
#else
    float opacity = 0.0;
    for (int i = 0; i < frame.counts.x; ++i) {
        vec3 L = frame.sunDirToLight[i].xyz;
        TwigShading t = resolved ? twigShade(L, V, axis, clamp(across, -1.0, 1.0), p)
                                 : twigShadeWidthAveragedNodes(L, V, axis, p, 4);
        opacity = t.opacity;
        vec3 reflected = kd * (PHONG_INV_PI * t.diffuse);
#if LOD_SPECULAR
        reflected += uSpecular * t.specular;
#endif
        radiance += sunVisible[i] * frame.sunRadiance[i].rgb * reflected;
    }
    if (frame.counts.x == 0) {
        opacity = resolved ? twigShade(V, V, axis, clamp(across, -1.0, 1.0), p).opacity
                           : twigShadeWidthAveragedNodes(V, V, axis, p, 4).opacity;
    }
#endif
    radiance += kd * frame.skyAmbient.rgb * lodConeSkyFactor(V, axis, uNeedles.w) * opacity * skyVisible;
    return vec4(radiance, opacity);
}

#if !TWIG_SELF_SHADOWING
// The tabulated twig's opacity averaged over its width (lodTwigLight's, unresolved).
float lodTwigWidthOpacity(vec3 V, vec3 axis, float scale, float coneSpacingWorld) {
    TwigParams p = twigParams(uNeedles.x, uNeedles.y * scale, uNeedles.z * scale, uNeedles.w, coneSpacingWorld,
                              uShininess);
    return twigVisibility(dot(V, axis), p.coneSpacing / p.needleLength, 1.0 + 2.0 * p.needleRadius / p.twigRadius)
        .opacity;
}
#endif

// Narrower than a pixel, the strip carries the whole twig: its coverage is normalised to the
// explicit twig's union, n cones' unions (render::coneUnionTable) times the twig overlap U
// (render::twigOverlapTable), instead of the medium's width-averaged opacity over the
// cylinder's projected area (which treats the cones as independent layers). The returned
// gain g multiplies the coverage; the light keeps its mean per covered area.
float lodTwigUnionArea(vec3 V, vec3 axis, float lengthWorld, float coneSpacingWorld, float scale) {
    float cv = dot(V, axis);
    float n = max(floor(lengthWorld / max(coneSpacingWorld, 1e-30) + 0.5), 1.0);
    float l = uNeedles.z * scale, r = uNeedles.y * scale;
    return twigUnionFraction(n, coneSpacingWorld / l, cv, uNeedles.w) * n * coneUnion(cv) * uNeedles.x * r * l;
}

float lodTwigUnionGain(vec3 V, vec3 axis, float lengthWorld, float coneSpacingWorld, float scale, float opacity) {
    if (!(opacity > 0.0)) return 0.0;
    float twigRadius = uNeedles.z * scale * sin(uNeedles.w);
    float mediumArea = opacity * needleProjectedArea(V, axis, twigRadius, lengthWorld);
    return lodTwigUnionArea(V, axis, lengthWorld, coneSpacingWorld, scale) / max(mediumArea, 1e-30);
}

#if !TWIG_SELF_SHADOWING
// A resolved twig (lod/twig_strip.frag) carries the explicit twig's union as the unresolved
// strips do, over the sides of its cylinder (no caps: the strip is discarded past its ends)
// and the last cone's tip beyond it (tipWorld, lod/strip.vert): its chords' depth scale k.
float lodTwigResolvedDepthScale(vec3 V, vec3 axis, float lengthWorld, float tipWorld, float coneSpacingWorld,
                                float scale) {
    TwigParams p = twigParams(uNeedles.x, uNeedles.y * scale, uNeedles.z * scale, uNeedles.w, coneSpacingWorld,
                              uShininess);
    float sides = 2.0 * p.twigRadius * (lengthWorld + tipWorld) * length(cross(axis, V));
    float mean = lodTwigUnionArea(V, axis, lengthWorld, coneSpacingWorld, scale) / max(sides, 1e-30);
    return lodTwigChordDepthScale(V, axis, p, mean);
}
#endif

#endif
