// Level 4's light per covered area, once per tree (V from the eye to the sphere's centre, as
// level 3's sub-pixel twigs are shaded): for twigs and for wood, from the prototype's light and
// direction tables, summed over the suns and the sky. Read by the volume's vertex stage
// (lod/tree_volume.vert) and by the splat of the sub-pixel trees (lod/tree_proxy.comp), so
// that a splatted tree has the light its proxy had. Needs lod/tree_volume.glsl.
#ifndef CONIFER_LOD_TREE_VOLUME_LIGHT_GLSL
#define CONIFER_LOD_TREE_VOLUME_LIGHT_GLSL

#include "lib/phong.glsl"
#include "lib/shadow.glsl"

struct TreeVolumeLight {
    vec3 twig, wood;       // per covered area; without SKY_OCCLUSION the sky's light included
    vec3 twigSky, woodSky; // SKY_OCCLUSION: the sky's part, unoccluded (else zero)
    vec2 gain;             // (G_twig(V), G_wood(V))
};

// Tree t of prototype record r, its sphere's centre `centre` (world), V (world, unit, towards
// the eye) and Vt the same in tree space.
TreeVolumeLight treeVolumeLight(TreeInstanceGpu t, TreeVolumeRecord r, vec3 centre, vec3 Vt) {
    TreeVolumeLight o;
    // The tables are in tree space.
    vec4 dirs = texture(uDirections, vec3(treeDirectionCoord(Vt), float(r.blocks.w)));
    vec3 tint = t.tintRotation.rgb;
    vec3 kdN = r.needleDiffuse.xyz * tint, kdB = r.barkDiffuse.xyz * tint;
    o.twig = kdN * frame.skyAmbient.rgb * dirs.y;
    o.wood = kdB * frame.skyAmbient.rgb * dirs.w;
    o.twigSky = o.woodSky = vec3(0.0);
#if SKY_OCCLUSION
    // Sky occlusion (lib/sky_occlusion.glsl): the sky's light apart, occluded per step of the
    // fragments' march (lod/tree_volume_sky.glsl), or by the prototype's mean S.
    o.twigSky = o.twig;
    o.woodSky = o.wood;
    o.twig = o.wood = vec3(0.0);
#endif
    // Sun shadows (SHADOWS, lib/shadow.glsl): the light reaching the crown's centre, as
    // levels 2 and 3 take it at each cone and twig.
    vec4 sunVisible = sunVisibility(centre, vec3(0.0));
    for (int i = 0; i < frame.counts.x; ++i) {
        vec3 Lt = worldDirToTree(t, frame.sunDirToLight[i].xyz);
        vec4 l = texture(uLight, treeLightAtlasCoord(r, Vt, Lt));
        vec3 E = frame.sunRadiance[i].rgb * sunVisible[i];
        o.twig += E * (kdN * (PHONG_INV_PI * l.x) + r.needleSpecular.xyz * l.y);
        o.wood += E * (kdB * (PHONG_INV_PI * l.z) + r.barkSpecular.xyz * l.w);
    }
    o.gain = dirs.xz;
    return o;
}

#endif
