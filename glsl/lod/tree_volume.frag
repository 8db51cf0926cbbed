#version 450 core
// Level 4: the eye ray of this pixel through the prototype's crown volume (lib/tree.glsl,
// treeVolumeMarch), in tree space; premultiplied light = the twigs' and the wood's shares of
// the covered fraction times their light per covered area (lod/tree_volume.vert). Trees of
// a few pixels blend in their integrated coverage (vOpacity), uniform over the proxy. The
// fragment's depth is the proxy's (the grid box's nearest corner), which the atmosphere reads.
// In the sun's view (SHADOW_CASTER) the optical depth's moments along the light instead.
#include "lod/tree_volume.glsl"
flat in int vPrototype; // the tree's prototype (lod/tree_volume.vert)
#define uSkyPrototype vPrototype
#include "lib/fragment_out.glsl"
#include "lib/sky_occlusion.glsl"
#if SKY_OCCLUSION
#include "lod/tree_volume_sky.glsl"
flat in vec3 vTwigSky;
flat in vec3 vWoodSky;
#else
const vec3 vTwigSky = vec3(0.0); // the sky's light is in vTwigLight, vWoodLight
const vec3 vWoodSky = vec3(0.0);
#endif

flat in vec3 vTwigLight;
flat in vec3 vWoodLight;
flat in vec2 vGain;
flat in vec2 vOpacity;
flat in float vResolved;
flat in int vTree;
flat in vec4 vBoxMin; // the prototype's volume (lod/tree_volume.vert)
flat in vec3 vBoxMax;
flat in vec3 vAtlasMin;
flat in vec3 vAtlasMax;
flat in ivec4 vOccupancy;
flat in ivec3 vBlocks;
layout(location = 0) out vec4 outColor;

// The grid's box, for the rays' spans; and the same cells seen through the density atlas, for
// lib/tree.glsl's treeDensity (the atlas' box maps the grid's box onto its own texels).
TreeVolume treeVolumeBox() { return TreeVolume(vBoxMin.xyz, vBoxMax, vBoxMin.w); }
TreeVolume treeVolumeAtlas() { return TreeVolume(vAtlasMin, vAtlasMax, vBoxMin.w); }

flat in float vFade; // the draw record's cross-fade weight (lod/lod_items.glsl)

// The tree layer (render/lod_pass.hpp, docs/lod.md "The tree layer"; not in the sun's view):
// the crowns are drawn front to back with the "under" operator, so the layer's alpha at this
// pixel is what the crowns in front covered; from the second slice on it is read here
// (glTextureBarrier between slices). Where the transmittance they left is below
// ε = TREE_LAYER_CULL_TRANSMITTANCE the crown is not marched at all, and elsewhere its march
// stops once front · T is below ε: what is dropped lies behind a point of the ray whose
// transmittance is below ε, so it moves each channel by less than ε times the brightest
// radiance behind that point (other crowns' light per covered area, the terrain, the sky).
layout(binding = 6) uniform sampler2D uTreeLayer;
uniform int uLayerCull; // 1: read the layer and cull (render::CrownOcclusion::Cull)
#define TREE_LAYER_CULL_TRANSMITTANCE TREE_OPAQUE_TRANSMITTANCE
// Tests and --count-marches: (fragments marched, fragments culled by the layer), one atomic
// each, only where uCountMarches is 1.
uniform int uCountMarches;
// The march matched to the pixel footprint (lib/tree.glsl treeVolumeMarchFootprint; 0: every
// ray a cell a step through the full density, render::LodPass::setFootprintMarch).
uniform int uFootprintMarch;
layout(std430, binding = 24) buffer TreeMarchCounts { uint treeMarchCounts[2]; };

#if SHADOW_CASTER
// The sun's view (render/shadow_pass, issue #15): level 4 as a shadow caster. The parallel ray
// through this texel, from its points on the near and far planes (reversed Z: 1 near; as
// lod/cone_resolved.frag, the sun's nominal eye 100 km away would cost the march its
// precision), marched through the same medium as the eye's (lib/tree.glsl: σ = ρ · G(L), G
// for the direction towards the sun); it writes the moments (Σ Δτ, Σ Δτ z, Σ Δτ z²) of the
// optical depth at the depths z along the light where the medium lies, which is what the
// other levels' layers sum to (lib/fragment_out.glsl), so a receiver inside the crown gets the
// part of the crown in front of it (lib/shadow.glsl). A cross-fade weight w turns the
// coverage 1 − e^(−τ) into w (1 − e^(−τ)), as finishFragment does for the other levels.
vec3 treeVolumeCasterMoments(TreeInstanceGpu t) {
    vec2 ndc = gl_FragCoord.xy / frame.viewport.xy * 2.0 - 1.0;
    vec4 pNear = frame.inverseViewProjection * vec4(ndc, 1.0, 1.0);
    vec4 pFar = frame.inverseViewProjection * vec4(ndc, 0.0, 1.0);
    float scale = t.positionScale.w;
    vec3 a = worldDirToTree(t, pNear.xyz / pNear.w - t.positionScale.xyz) / scale;
    vec3 b = worldDirToTree(t, pFar.xyz / pFar.w - t.positionScale.xyz) / scale;
    float len = length(b - a);
    vec3 dir = (b - a) / len;
    TreeVolume v = treeVolumeBox(), atlas = treeVolumeAtlas();
    vec2 span = treeBoxInterval(v.gridMin, v.gridMax, a, dir);
    if (!(span.y > span.x)) return vec3(0.0);
    int steps = treeMarchSteps(span, 0.5 * v.cell);
    float ds = (span.y - span.x) / float(steps);
    float range = env.sunShadowParams[0].z; // the map's depth range (m): z = (0.5 - window depth) range
    vec3 m = vec3(0.0);
    for (int k = 0; k < steps; ++k) {
        float s = span.x + (float(k) + 0.5) * ds;
        float dTau = dot(treeDensity(uDensity, atlas, a + s * dir), vGain) * ds;
        float z = (s / len - 0.5) * range; // window depth 1 - s / len (orthographic: linear)
        m += dTau * vec3(1.0, z, z * z);
    }
    if (!(m.x > 0.0)) return vec3(0.0);
    float alpha = min(vFade * (1.0 - exp(-m.x)), 0.9999);
    return m * (-log(1.0 - alpha) / m.x);
}
#endif

void main() {
#if SHADOW_CASTER
    // Trees of a few texels: their integrated coverage at the square's depth; larger: marched.
    vec4 integratedMoments = finishFragment(vFade * vec4(0.0, 0.0, 0.0, vOpacity.x));
    vec4 moments = integratedMoments;
    if (vResolved > 0.0) moments = mix(integratedMoments, vec4(treeVolumeCasterMoments(trees[vTree]), 0.0), vResolved);
    if (!(moments.x > 0.0)) discard;
    outColor = moments;
    return;
#endif
    // The transmittance that the crowns in front of this one left at this pixel (1: no layer).
    float front = 1.0;
    if (uLayerCull != 0) {
        front = 1.0 - texelFetch(uTreeLayer, ivec2(gl_FragCoord.xy), 0).a;
        if (front < TREE_LAYER_CULL_TRANSMITTANCE) {
            if (uCountMarches != 0) atomicAdd(treeMarchCounts[1], 1u);
            discard;
        }
    }
    // The march stops where the pixel's transmittance, front · T, is below ε (front >= ε here).
    float stopTransmittance = TREE_LAYER_CULL_TRANSMITTANCE / front;
    // The sky's light occluded: by the prototype's mean S for the integrated square, by S along
    // the ray for the march (lod/tree_volume_sky.glsl).
    vec4 integrated = vOpacity.x * vec4(treeIntegratedLight(vOpacity.y, vTwigLight, vWoodLight, vTwigSky, vWoodSky,
                                                            skyVisibilityMean()), 1.0);
    vec4 marched = vec4(0.0);
    if (vResolved > 0.0) {
        if (uCountMarches != 0) atomicAdd(treeMarchCounts[0], 1u);
        TreeInstanceGpu t = trees[vTree];
        // This pixel's eye ray (the frame's jitter is in the matrices).
        vec2 ndc = gl_FragCoord.xy / frame.viewport.xy * 2.0 - 1.0;
        vec4 p = frame.inverseViewProjection * vec4(ndc, 0.5, 1.0);
        vec3 dir = normalize(p.xyz / p.w - frame.eyeWorld.xyz);
        float scale = t.positionScale.w;
        vec3 origin = worldDirToTree(t, frame.eyeWorld.xyz - t.positionScale.xyz) / scale;
        vec3 dirTree = worldDirToTree(t, dir);
        TreeVolume box = treeVolumeBox(), atlas = treeVolumeAtlas();
        vec2 span = treeBoxInterval(box.gridMin, box.gridMax, origin, dirTree);
        // The pixel's footprint across the ray where it enters the grid's box, in cells
        // (viewport.z: the pixel angle of the viewport drawn, the tree layer's where reduced;
        // tree units, as origin and span): the box's nearest point on the ray, so the smallest
        // footprint along it. Below 2 cells: level 0, the full march.
        int level = uFootprintMarch != 0 ? treeFootprintLevel(frame.viewport.z * span.x / box.cell) : 0;
        // Only the stretch between the first and the last occupied block (lib/tree.glsl); at a
        // coarse level widened by the pre-filtered density's reach, within its wider box.
        span = treeOccupiedSpanIn(uOccupancy, vOccupancy.xyz, vBlocks, box, vOccupancy.w, origin, dirTree, span);
        if (level > 0) {
            TreeVolume wide = treeFootprintBox(box, level);
            vec2 wideSpan = treeBoxInterval(wide.gridMin, wide.gridMax, origin, dirTree);
            float reach = treeFootprintReach(box, level);
            span = vec2(max(span.x - reach, wideSpan.x), min(span.y + reach, wideSpan.y));
        }
#if SKY_OCCLUSION
        TreeMarchSky ms = treeVolumeMarchSkySpanLevel(uDensity, uDensityMips, level, atlas, origin, dirTree, vGain,
                                                      span, stopTransmittance);
        TreeMarch m = ms.march;
        marched = vec4(m.twig * vTwigLight + m.wood * vWoodLight + ms.sky.x * vTwigSky + ms.sky.y * vWoodSky,
                       1.0 - m.transmittance);
#else
        TreeMarch m = treeVolumeMarchFootprint(uDensity, uDensityMips, level, atlas, origin, dirTree, vGain, span,
                                               stopTransmittance);
        marched = vec4(m.twig * vTwigLight + m.wood * vWoodLight, 1.0 - m.transmittance);
#endif
    }
    vec4 c = mix(integrated, marched, vResolved);
    if (!(c.a > 0.0)) discard;
    // Aerial perspective, or the sun's view's optical depth (lib/fragment_out.glsl).
    outColor = finishFragment(vFade * c);
}
