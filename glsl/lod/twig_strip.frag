#version 450 core
// Level 3: a twig (seed §4.2.3) drawn as a strip over its cylinder of radius R = l sin(phi)
// (glsl/lod/strip.vert with ITEM_KIND 2). At least a pixel wide, the fragment's eye ray
// crosses the cylinder on the chord at offset vAcross * R (the sign along axis x V, as
// twigShade expects): twigShade gives that chord's opacity and light with self-shadowing.
// Narrower than a pixel, a fragment stands for the whole width: the 4-chord width average
// (twigShadeWidthAveragedNodes, lib/twig.glsl) times the cylinder's share of the strip (vCoverage).
//   radiance = sum_suns E (kd/pi diffuse + ks specular) + kd skyAmbient <(1 + N.y)/2> opacity
// (twigShade's light is per screen area, i.e. premultiplied by its opacity).
#include "lib/phong.glsl"
#include "lib/lod_shading.glsl"
// No shadowing between needles unless the scene asks for it (lod.twig_self_shadowing, set by
// render/lod_pass): level 0's explicit needles and level 2's cones have none, and with it
// level 3 was 15-30 % darker per covered area than level 0 on the whole tree
// (tests/lod/test_lod_tree_error, docs/lod-accuracy.md).
#ifndef TWIG_SELF_SHADOWING
#define TWIG_SELF_SHADOWING 0
#endif
#include "lib/twig.glsl"
#include "lod/lod_overlap.glsl"

in vec3 vPositionWorld;
in float vAcross;
in float vAlongWorld;
in float vCoverage;
flat in vec3 vAxisWorld;
flat in float vLengthWorld;
flat in float vRadiusWorld;
flat in float vResolved;
flat in vec3 vTint;
flat in float vScale;
flat in float vConeSpacingWorld;
layout(location = 0) out vec4 outColor;

uniform vec3 uDiffuse;
uniform vec3 uSpecular;
uniform float uShininess;
uniform float uFade;
uniform vec4 uNeedles; // N, r, l (tree space), phi (rad)

TwigShading twigAt(vec3 L, vec3 V, vec3 axis, TwigParams p, bool resolved) {
    return resolved ? twigShade(L, V, axis, clamp(vAcross, -1.0, 1.0), p)
                    : twigShadeWidthAveragedNodes(L, V, axis, p, 4);
}

void main() {
    vec3 axis = normalize(vAxisWorld);
    vec3 V = normalize(frame.eyeWorld.xyz - vPositionWorld);
    bool resolved = vResolved > 0.5;
    if (resolved && (vAlongWorld < 0.0 || vAlongWorld > vLengthWorld)) discard;
    TwigParams p = twigParams(uNeedles.x, uNeedles.y * vScale, uNeedles.z * vScale, uNeedles.w,
                              vConeSpacingWorld, uShininess);
    vec3 kd = uDiffuse * vTint;
    float opacity = 0.0;
    vec3 radiance = vec3(0.0);
    for (int i = 0; i < frame.counts.x; ++i) {
        vec3 L = frame.sunDirToLight[i].xyz;
        TwigShading t = twigAt(L, V, axis, p, resolved);
        opacity = t.opacity;
        vec3 reflected = kd * (PHONG_INV_PI * t.diffuse);
#if LOD_SPECULAR
        reflected += uSpecular * t.specular;
#endif
        radiance += frame.sunRadiance[i].rgb * reflected;
    }
    if (frame.counts.x == 0) opacity = twigAt(V, V, axis, p, resolved).opacity;
    radiance += kd * frame.skyAmbient.rgb * lodConeSkyFactor(V, axis, uNeedles.w) * opacity;
    float share = resolved ? 1.0 : clamp(vCoverage, 0.0, 1.0);
    // Narrower than a pixel, the strip carries the whole twig: its coverage is normalised to
    // the explicit twig's union, n cones' unions (render::coneUnionTable) times the twig
    // overlap U (render::twigOverlapTable), instead of the medium's width-averaged opacity
    // over the cylinder's projected area (which treats the cones as independent layers).
    // The light keeps its mean per covered area (scaled alike). Resolved twigs keep the
    // chord-by-chord medium.
    if (!resolved && opacity > 0.0) {
        float cv = dot(V, axis);
        float n = max(floor(vLengthWorld / max(vConeSpacingWorld, 1e-30) + 0.5), 1.0);
        float l = uNeedles.z * vScale, r = uNeedles.y * vScale;
        float twigArea = twigUnionFraction(n, vConeSpacingWorld / l, cv, uNeedles.w) * n * coneUnion(cv) *
                         uNeedles.x * r * l;
        float mediumArea = opacity * needleProjectedArea(V, axis, p.twigRadius, vLengthWorld);
        float g = twigArea / max(mediumArea, 1e-30);
        // A pixel cannot be more than covered: the light saturates alike.
        share = min(share * g * opacity, 1.0) / opacity;
    }
    outColor = uFade * share * vec4(radiance, opacity);
}
