#version 450 core
#if LOD_DRAW_PARAMETERS
#extension GL_ARB_shader_draw_parameters : require
#endif
// Level 4: one proxy per tree, fitted once per tree by lod/tree_proxy.comp (lod/tree_proxy.glsl:
// a rectangle, quad or trapezoid around the crown; 4 vertices, indexed (0, 1, 2), (2, 1, 3) as
// the strips), at the depth of the grid box's nearest corner. The tree is shaded here once (V from the eye to the sphere's centre, as level 3's
// sub-pixel twigs are): its light per covered area for twigs and for wood, from the
// prototype's light and direction tables, summed over the suns and the sky; the fragments
// only march the coverage (lod/tree_volume.frag).
#include "lod/tree_volume.glsl"
flat out int vPrototype; // the tree's prototype: its record and its sky grid (lib/sky_occlusion.glsl)
// (Read through the record, not vPrototype: an output read before main writes it.)
#define uSkyPrototype int(treeVolumePrototypes[lodDraws[lodDrawIndex() + gl_VertexID / 4].instance])
#include "lod/tree_volume_light.glsl"
#include "lod/lod_items.glsl"
#include "lib/sky_occlusion.glsl"
#include "lod/tree_proxy.glsl"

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
    vBoxMin = r.gridMin;
    vBoxMax = r.gridMax.xyz;
    vAtlasMin = r.atlasMin.xyz;
    vAtlasMax = r.atlasMax.xyz;
    vOccupancy = r.occupancy;
    vBlocks = r.blocks.xyz;
    // The proxy, fitted once per tree (lod/tree_proxy.comp): this vertex's corner.
    TreeProxyGpu proxy = treeProxies[lodDrawIndex() + gl_VertexID / 4];
    vResolved = proxy.depth.w;
    if (vResolved < 0.0) {
        gl_Position = vec4(0.0, 0.0, 2.0, 1.0); // the eye inside the sphere: not drawn
        return;
    }
    int corner = gl_VertexID % 4;
    vec2 cornerPx = corner == 0 ? proxy.corners01.xy : corner == 1 ? proxy.corners01.zw : corner == 2 ? proxy.corners23.xy : proxy.corners23.zw;
    gl_Position = vec4((cornerPx / frame.viewport.xy * 2.0 - 1.0) * proxy.depth.y, proxy.depth.x, proxy.depth.y);
    vec3 centre = treeToWorld(t, r.sphere.xyz);
    vec3 toEye = frame.eyeWorld.xyz - centre;
    vec3 V = toEye / max(length(toEye), 1e-30);
    vec3 Vt = worldDirToTree(t, V);
    // Light per covered area, twigs and wood (lod/tree_volume_light.glsl, the splat's too).
    TreeVolumeLight light = treeVolumeLight(t, r, centre, Vt);
    vTwigLight = light.twig;
    vWoodLight = light.wood;
#if SKY_OCCLUSION
    vTwigSky = light.twigSky;
    vWoodSky = light.woodSky;
#endif
    vGain = light.gain;
    vOpacity = vec2(min(proxy.depth.z, 1.0),
                    texture(uOpacity, vec3(treeDirectionCoord(Vt), float(r.blocks.w))).g);
}
