#version 450 core
// Level 4: the eye ray of this pixel through the prototype's crown volume (lib/tree.glsl,
// treeVolumeMarch), in tree space; premultiplied light = the twigs' and the wood's shares of
// the covered fraction times their light per covered area (lod/tree_volume.vert). Trees of
// a few pixels blend in their integrated coverage (vOpacity), uniform over the square. The
// fragment's depth is the sphere's front (the square's), which the atmosphere reads.
#include "lod/tree_volume.glsl"
#include "lib/fragment_out.glsl"

flat in vec3 vTwigLight;
flat in vec3 vWoodLight;
flat in vec2 vGain;
flat in vec2 vOpacity;
flat in float vResolved;
flat in int vTree;
layout(location = 0) out vec4 outColor;

flat in float vFade; // the draw record's cross-fade weight (lod/lod_items.glsl)

void main() {
    vec4 integrated = vOpacity.x * vec4(vOpacity.y * vTwigLight + (1.0 - vOpacity.y) * vWoodLight, 1.0);
    vec4 marched = vec4(0.0);
    if (vResolved > 0.0) {
        TreeInstanceGpu t = trees[vTree];
        // This pixel's eye ray (the frame's jitter is in the matrices).
        vec2 ndc = gl_FragCoord.xy / frame.viewport.xy * 2.0 - 1.0;
        vec4 p = frame.inverseViewProjection * vec4(ndc, 0.5, 1.0);
        vec3 dir = normalize(p.xyz / p.w - frame.eyeWorld.xyz);
        float scale = t.positionScale.w;
        vec3 origin = worldDirToTree(t, frame.eyeWorld.xyz - t.positionScale.xyz) / scale;
        TreeMarch m = treeVolumeMarch(uDensity, treeVolume(), origin, worldDirToTree(t, dir), vGain);
        marched = vec4(m.twig * vTwigLight + m.wood * vWoodLight, 1.0 - m.transmittance);
    }
    vec4 c = mix(integrated, marched, vResolved);
    if (!(c.a > 0.0)) discard;
    // Aerial perspective, or the sun's view's optical depth (lib/fragment_out.glsl).
    outColor = finishFragment(vFade * c);
}
