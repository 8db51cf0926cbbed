#version 450 core
// Level 4: the eye ray of this pixel through the prototype's crown volume (lib/tree.glsl,
// treeVolumeMarch), in tree space; premultiplied light = the twigs' and the wood's shares of
// the covered fraction times their light per covered area (lod/tree_volume.vert). Trees of
// a few pixels blend in their integrated coverage (vOpacity), uniform over the square. The
// fragment's depth is the sphere's front (the square's), which the atmosphere reads.
#include "lod/tree_volume.glsl"
#include "lib/fragment_out.glsl"
#include "lib/sky_occlusion.glsl"
#if SKY_OCCLUSION
#include "lod/tree_volume_sky.glsl"
flat in vec3 vTwigSky;
flat in vec3 vWoodSky;
#endif

flat in vec3 vTwigLight;
flat in vec3 vWoodLight;
flat in vec2 vGain;
flat in vec2 vOpacity;
flat in float vResolved;
flat in int vTree;
layout(location = 0) out vec4 outColor;

uniform float uFade;

void main() {
    vec4 integrated = vOpacity.x * vec4(vOpacity.y * vTwigLight + (1.0 - vOpacity.y) * vWoodLight, 1.0);
    vec4 marched = vec4(0.0);
#if SKY_OCCLUSION
    // The sky's light occluded: by the prototype's mean S for the integrated square, by S
    // along the ray for the march (lod/tree_volume_sky.glsl).
    vec2 skyMean = skyVisibilityMean();
    integrated.rgb += vOpacity.x * (vOpacity.y * skyMean.x * vTwigSky + (1.0 - vOpacity.y) * skyMean.y * vWoodSky);
#endif
    if (vResolved > 0.0) {
        TreeInstanceGpu t = trees[vTree];
        // This pixel's eye ray (the frame's jitter is in the matrices).
        vec2 ndc = gl_FragCoord.xy / frame.viewport.xy * 2.0 - 1.0;
        vec4 p = frame.inverseViewProjection * vec4(ndc, 0.5, 1.0);
        vec3 dir = normalize(p.xyz / p.w - frame.eyeWorld.xyz);
        float scale = t.positionScale.w;
        vec3 origin = worldDirToTree(t, frame.eyeWorld.xyz - t.positionScale.xyz) / scale;
#if SKY_OCCLUSION
        TreeMarchSky ms = treeVolumeMarchSky(uDensity, treeVolume(), origin, worldDirToTree(t, dir), vGain);
        TreeMarch m = ms.march;
        marched = vec4(m.twig * vTwigLight + m.wood * vWoodLight + ms.sky.x * vTwigSky + ms.sky.y * vWoodSky,
                       1.0 - m.transmittance);
#else
        TreeMarch m = treeVolumeMarch(uDensity, treeVolume(), origin, worldDirToTree(t, dir), vGain);
        marched = vec4(m.twig * vTwigLight + m.wood * vWoodLight, 1.0 - m.transmittance);
#endif
    }
    vec4 c = mix(integrated, marched, vResolved);
    if (!(c.a > 0.0)) discard;
    // Aerial perspective, or the sun's view's optical depth (lib/fragment_out.glsl).
    outColor = finishFragment(uFade * c);
}
