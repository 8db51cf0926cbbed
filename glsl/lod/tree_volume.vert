#version 450 core
#if LOD_DRAW_PARAMETERS
#extension GL_ARB_shader_draw_parameters : require
#endif
// Level 4: one proxy per tree, a rectangle of whole pixels over the tree's density grid box
// (4 vertices, indexed (0, 1, 2), (2, 1, 3) as the strips), at the depth of the box's nearest
// corner. The tree is shaded here once (V from the eye to the sphere's centre, as level 3's
// sub-pixel twigs are): its light per covered area for twigs and for wood, from the
// prototype's light and direction tables, summed over the suns and the sky; the fragments
// only march the coverage (lod/tree_volume.frag).
#include "lod/tree_volume.glsl"
flat out int vPrototype; // the tree's prototype: its record and its sky grid (lib/sky_occlusion.glsl)
// (Read through the record, not vPrototype: an output read before main writes it.)
#define uSkyPrototype int(treeVolumePrototypes[lodDraws[lodDrawIndex() + gl_VertexID / 4].instance])
#include "lib/phong.glsl"
#include "lib/shadow.glsl"
#include "lod/lod_items.glsl"
#include "lib/sky_occlusion.glsl"

flat out vec3 vTwigLight;  // per covered area
flat out vec3 vWoodLight;
flat out vec2 vGain;       // (G_twig(V), G_wood(V))
flat out vec2 vOpacity;    // (integrated coverage over the proxy's area, twig share)
flat out float vResolved;  // weight of the marched coverage
flat out int vTree;
flat out float vFade;
// The fragments' volume (lod/tree_volume.frag), from the prototype's record once per vertex:
// flat varyings, not a record read per fragment.
flat out vec4 vBoxMin;     // xyz the density grid's box (tree space), w its cell
flat out vec3 vBoxMax;
flat out vec3 vAtlasMin;   // the same cells through the density atlas (TreeVolumeRecord)
flat out vec3 vAtlasMax;
flat out ivec4 vOccupancy; // xyz its first block in the occupancy atlas, w cells per block
flat out ivec3 vBlocks;
#if SKY_OCCLUSION
flat out vec3 vTwigSky;    // the sky's part of vTwigLight, unoccluded (the fragments weight it by S)
flat out vec3 vWoodSky;
#endif

void main() {
    // Consecutive trees of one draw: records base instance + 0, 1, ... (4 vertices each).
    LodDrawRecord d = lodDraws[lodDrawIndex() + gl_VertexID / 4];
    vTree = int(d.instance);
    vFade = d.fade;
    TreeInstanceGpu t = trees[vTree];
    vPrototype = int(treeVolumePrototypes[vTree]);
    TreeVolumeRecord r = treeVolumeRecords[vPrototype];
    vec3 gridMin = r.gridMin.xyz, gridMax = r.gridMax.xyz;
    vBoxMin = r.gridMin;
    vBoxMax = gridMax;
    vAtlasMin = r.atlasMin.xyz;
    vAtlasMax = r.atlasMax.xyz;
    vOccupancy = r.occupancy;
    vBlocks = r.blocks.xyz;
    int corner = gl_VertexID % 4;
    float scale = t.positionScale.w;
    vec3 centre = treeToWorld(t, r.sphere.xyz);
    float radius = scale * r.sphere.w;
    vec3 toEye = frame.eyeWorld.xyz - centre;
    float dist = length(toEye);
    vec3 V = toEye / max(dist, 1e-30);
    vec4 clipCentre = frame.viewProjection * vec4(centre, 1.0);
    vec4 clipFront = frame.viewProjection * vec4(centre + V * min(radius, 0.999 * dist), 1.0);
    if (dist <= radius || clipCentre.w <= 0.0 || clipFront.w <= 0.0) {
        gl_Position = vec4(0.0, 0.0, 2.0, 1.0); // the eye inside the sphere: not drawn
        return;
    }
    // The proxy, of whole pixels. Where the fragments march: the screen rectangle of the
    // prototype's density grid box (8 corners projected), at the depth of its nearest corner.
    // For a conifer (tall, narrow) that is 3-10x fewer pixels than a square over the bounding
    // sphere, and every pixel whose ray meets the box is inside it (the box projects inside
    // the rectangle of its corners). Where the tree is drawn with its integrated coverage
    // only: a square of TREE_TINY_FILL of its diameter (at least one pixel), so a tree below a
    // pixel is one pixel, not a blob.
    vec2 viewport = frame.viewport.xy;
    float pixelWorld = frame.viewport.z * dist;
    float radiusPx = radius / pixelWorld / sqrt(max(1.0 - (radius * radius) / (dist * dist), 1e-6));
    vResolved = smoothstep(TREE_RESOLVED_PX0, TREE_RESOLVED_PX1, 2.0 * radiusPx);
    vec2 lowPx, highPx;
    vec4 clipNear = clipFront;
    bool boxInFront = true;
    if (vResolved > 0.0) {
        lowPx = vec2(1e30);
        highPx = vec2(-1e30);
        for (int k = 0; k < 8; ++k) {
            vec3 c = mix(gridMin, gridMax, vec3(k & 1, (k >> 1) & 1, (k >> 2) & 1));
            vec4 clip = frame.viewProjection * vec4(treeToWorld(t, c), 1.0);
            if (clip.w <= 1e-6 * dist) {
                boxInFront = false;
                break;
            }
            vec2 px = (clip.xy / clip.w * 0.5 + 0.5) * viewport;
            lowPx = min(lowPx, px);
            highPx = max(highPx, px);
            if (clip.w < clipNear.w) clipNear = clip;
        }
        lowPx = floor(lowPx);
        highPx = ceil(highPx);
        // A corner nearer than the near plane (reversed Z: depth above 1) would clip the
        // whole proxy away: keep the sphere's front there.
        if (clipNear.z > clipNear.w) clipNear = clipFront;
    }
    if (vResolved <= 0.0 || !boxInFront) {
        // The tiny square, or a box reaching behind the eye (a forced level 4 close up): the
        // square over the sphere, as the box has no rectangle then.
        float n = vResolved > 0.0 ? ceil(2.0 * radiusPx) + 2.0 : max(1.0, floor(2.0 * TREE_TINY_FILL * radiusPx + 0.5));
        vec2 centrePx = (clipCentre.xy / clipCentre.w * 0.5 + 0.5) * viewport;
        lowPx = floor(centrePx - 0.5 * n + 0.5);
        highPx = lowPx + n;
        clipNear = clipFront;
    }
    vec2 cornerPx = mix(lowPx, highPx, vec2((corner & 1) == 1 ? 1.0 : 0.0, corner >= 2 ? 1.0 : 0.0));
    vec2 ndc = cornerPx / viewport * 2.0 - 1.0;
    gl_Position = vec4(ndc * clipNear.w, clipNear.z, clipNear.w);

    // Light per covered area (twigs, wood): the tables are in tree space.
    vec3 Vt = worldDirToTree(t, V);
    vec4 dirs = texture(uDirections, vec3(treeDirectionCoord(Vt), float(r.blocks.w)));
    vec3 tint = t.tintRotation.rgb;
    vec3 kdN = r.needleDiffuse.xyz * tint, kdB = r.barkDiffuse.xyz * tint;
    vTwigLight = kdN * frame.skyAmbient.rgb * dirs.y;
    vWoodLight = kdB * frame.skyAmbient.rgb * dirs.w;
#if SKY_OCCLUSION
    // Sky occlusion (lib/sky_occlusion.glsl): the sky's light apart, occluded per step of the
    // fragments' march (lod/tree_volume_sky.glsl).
    vTwigSky = vTwigLight;
    vWoodSky = vWoodLight;
    vTwigLight = vWoodLight = vec3(0.0);
#endif
    // Sun shadows (SHADOWS, lib/shadow.glsl): the light reaching the crown's centre, as
    // levels 2 and 3 take it at each cone and twig.
    vec4 sunVisible = sunVisibility(centre, vec3(0.0));
    for (int i = 0; i < frame.counts.x; ++i) {
        vec3 Lt = worldDirToTree(t, frame.sunDirToLight[i].xyz);
        vec4 l = texture(uLight, treeLightAtlasCoord(r, Vt, Lt));
        vec3 E = frame.sunRadiance[i].rgb * sunVisible[i];
        vTwigLight += E * (kdN * (PHONG_INV_PI * l.x) + r.needleSpecular.xyz * l.y);
        vWoodLight += E * (kdB * (PHONG_INV_PI * l.z) + r.barkSpecular.xyz * l.w);
    }
    vGain = dirs.xz;
    // The integrated coverage spread evenly over the proxy (its pixels at this distance).
    vec2 opacity = texture(uOpacity, vec3(treeDirectionCoord(Vt), float(r.blocks.w))).rg;
    vec2 proxyPx = highPx - lowPx;
    vOpacity = vec2(min(opacity.x * scale * scale / (proxyPx.x * proxyPx.y * pixelWorld * pixelWorld), 1.0), opacity.y);
}
