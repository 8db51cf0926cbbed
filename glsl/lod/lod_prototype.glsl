// The per-prototype constants of the level programs 1-3 (render/lod_pass.hpp), resident in one
// SSBO indexed by the drawn tree's prototype, so that one multi-draw covers the trees of every
// prototype in one back-to-front stream (render/gpu_lod.hpp). LOD_PROTOTYPES (render::LodPass
// sets it) turns the former per-draw uniforms into reads of the record: the names stay, each
// declaration elsewhere is skipped where its name is defined here (#ifndef uDiffuse, ...), so
// the shared libraries keep their uniforms for the other programs (probes, level-4 tables).
// Included by lod/lod_items.glsl (the vertex stages: the prototype of the draw record's tree,
// handed on in vLodPrototype) and first by the level fragment stages (which read vLodPrototype).
#ifndef CONIFER_LOD_PROTOTYPE_GLSL
#define CONIFER_LOD_PROTOTYPE_GLSL

#ifndef LOD_PROTOTYPES
#define LOD_PROTOTYPES 0
#endif

#if LOD_PROTOTYPES
// render::kConeUnionEntries, TwigOverlapTable, kStripOverlapWidths (lod/lod_overlap.glsl).
#define LOD_CONE_UNION_ENTRIES 33
#define LOD_TWIG_OVERLAP_ENTRIES 357
#define LOD_STRIP_OVERLAP_ENTRIES 15
#define LOD_CROWN_OVERLAP_ENTRIES 936 // render::kCrownOverlapEntries (13 views x 8 azimuths x 9 footprints)

// render::LodPrototypeShadingGpu (std430, 9248 bytes).
struct LodPrototypeShading {
    vec4 needleDiffuse;    // xyz kd, w shininess
    vec4 needleSpecular;   // xyz ks
    vec4 barkDiffuse;      // xyz kd below the bark band, w shininess
    vec4 barkSpecular;     // xyz ks
    vec4 barkUpperDiffuse; // xyz kd above the bark band (lib/bark.glsl)
    vec4 needles;          // N, r, l (tree space), phi (rad)
    vec4 shape;            // xy the bark band (tree space), z twig radius R = l sin(phi)
    uvec4 bases;           // x first cluster sphere, y first cone-table cell, z first twig-light word
    float coneUnion[LOD_CONE_UNION_ENTRIES];
    float twigOverlap[LOD_TWIG_OVERLAP_ENTRIES];
    float stripOverlap[LOD_STRIP_OVERLAP_ENTRIES];
    float crownCones[LOD_CROWN_OVERLAP_ENTRIES]; // lod/crown_overlap.glsl: level 2's
    float crownTwigs[LOD_CROWN_OVERLAP_ENTRIES]; // and level 3's
};
layout(std430, binding = 22) readonly buffer LodPrototypeShadings { LodPrototypeShading lodPrototypeShadings[]; };

#ifdef CONIFER_LOD_ITEMS_GLSL
// A vertex stage: the draw record's tree's prototype (render::LodPass, resident per instance).
layout(std430, binding = 19) readonly buffer TreePrototypes { uint treePrototypes[]; };
flat out uint vLodPrototype; // the vertex stage's main sets it for the fragment stage
uint lodPrototypeIndex() { return treePrototypes[lodDraw().instance]; }
#else
flat in uint vLodPrototype;
uint lodPrototypeIndex() { return vLodPrototype; }
#endif

#define LOD_SHADING lodPrototypeShadings[lodPrototypeIndex()]
#if defined(ITEM_KIND)
#if ITEM_KIND == 1
#define LOD_BARK_MATERIAL 1
#endif
#endif
#ifdef LOD_BARK_MATERIAL // the wood program
#define uDiffuse (LOD_SHADING.barkDiffuse.xyz)
#define uSpecular (LOD_SHADING.barkSpecular.xyz)
#define uShininess (LOD_SHADING.barkDiffuse.w)
#else
#define uDiffuse (LOD_SHADING.needleDiffuse.xyz)
#define uSpecular (LOD_SHADING.needleSpecular.xyz)
#define uShininess (LOD_SHADING.needleDiffuse.w)
#endif
#define uBarkUpperDiffuse (LOD_SHADING.barkUpperDiffuse.xyz)
#define uBarkBand (LOD_SHADING.shape.xy)
#define uTwigRadius (LOD_SHADING.shape.z)
#define uNeedles (LOD_SHADING.needles)
#define uConeUnion (LOD_SHADING.coneUnion)
#define uTwigOverlap (LOD_SHADING.twigOverlap)
#define uStripOverlap (LOD_SHADING.stripOverlap)
#if defined(ITEM_KIND)
#if ITEM_KIND == 2 // the twig program (level 3)
#define uCrownOverlap (LOD_SHADING.crownTwigs)
#endif
#endif
#ifndef uCrownOverlap // the cone programs (level 2)
#define uCrownOverlap (LOD_SHADING.crownCones)
#endif
#define uSkyPrototype int(lodPrototypeIndex())
#define LOD_CLUSTER_BASE int(LOD_SHADING.bases.x)
#define CONE_TABLE_BASE int(LOD_SHADING.bases.y)
#define TWIG_LIGHT_TABLE_BASE int(LOD_SHADING.bases.z)
#endif

#endif
