#version 450 core
// Level 3: a twig (seed §4.2.3) drawn as a strip over its cylinder of radius R = l sin(phi)
// (glsl/lod/strip.vert with ITEM_KIND 2). At least a pixel wide, the fragment's eye ray
// crosses the cylinder on the chord at offset vAcross * R (the sign along axis x V, as
// twigShade expects): that chord's opacity, its optical depth scaled so that the strip (the
// cylinder and the last cone's tip past it) carries the explicit twig's union, and the table's
// light per covered area (lod/twig_light.glsl).
// Narrower than a pixel, a fragment stands for the whole width: the width average, which does
// not change along the strip, comes from the vertices (vTwigLight, vTwigGain), times the
// cylinder's share of the strip (vCoverage) normalised to the twig's true union, times the
// crown overlap (vCrownScale, render/crown_overlap.hpp).
#include "lod/lod_prototype.glsl"
#include "lod/twig_light.glsl"
#include "lib/fragment_out.glsl"
#include "lib/sky_occlusion.glsl"

in vec3 vPositionWorld;
in float vAcross;
in float vAlongWorld;
in float vCoverage;
in vec4 vTwigLight; // unresolved: premultiplied light and opacity of the width average
in float vTwigGain; // unresolved: lodTwigUnionGain
in float vCrownScale; // unresolved: the crown overlap (lod/crown_overlap.glsl)
flat in vec3 vAxisWorld;
flat in float vLengthWorld;
flat in float vRadiusWorld;
flat in float vResolved;
flat in vec3 vTint;
flat in float vScale;
flat in float vConeSpacingWorld;
flat in float vTipWorld; // lod/strip.vert: the last cone's reach past the cylinder
in float vChordDepthScale; // resolved: the chords' depth scale k (lod/twig_light.glsl)
#if SKY_OCCLUSION
in float vSkyVisible; // lib/sky_occlusion.glsl, from the strip's ends
flat in vec2 vSkyEnds; // resolved: S over the cones at the base (x) and the top (y)
#else
const float vSkyVisible = 1.0;
#endif
layout(location = 0) out vec4 outColor;

flat in float vFade; // the draw record's cross-fade weight (lod/lod_items.glsl)

void main() {
    if (vResolved > 0.5) {
        if (vAlongWorld < 0.0 || vAlongWorld > vLengthWorld + vTipWorld) discard;
        vec3 V = normalize(frame.eyeWorld.xyz - vPositionWorld);
        vec3 axis = normalize(vAxisWorld);
#if SKY_OCCLUSION
        // S from the base's cones to the top's over the covered span [0, n dh + tip], each
        // cone's share of it alike as the explicit needles weigh them (not over the vertices'
        // span: dilated R / s_v below and by the tip above, it put a twig seen near end-on at
        // its top's S, the crown's rim; level 3 then kept 1.074 of level 0's occluded sky).
        float t = clamp(vAlongWorld / max(vLengthWorld + vTipWorld, 1e-30), 0.0, 1.0);
        float skyVisible = mix(vSkyEnds.x, vSkyEnds.y, t);
#else
        float skyVisible = 1.0;
#endif
        // The twig's union over the strip, in the chords' optical depth (lod/strip.vert).
        vec4 c = lodTwigLight(V, axis, vAcross, true, vChordDepthScale, vScale, vConeSpacingWorld,
                              uDiffuse * vTint, sunVisibility(vPositionWorld, vec3(0.0)), skyVisible);
        outColor = finishFragment(vFade * c);
        return;
    }
    float opacity = vTwigLight.a;
    if (!(opacity > 0.0)) discard;
    // A pixel cannot be more than covered: the light saturates alike.
    // The crown's twigs overlap each other more than independent layers (lod/crown_overlap.glsl).
    float share = vCrownScale * min(clamp(vCoverage, 0.0, 1.0) * vTwigGain * opacity, 1.0) / opacity;
    outColor = finishFragment(vFade * share * vTwigLight);
}
