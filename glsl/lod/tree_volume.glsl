// Level 4's proxy (lod/tree_volume.vert, .frag): every prototype's tables (render/lod_tree.hpp)
// and their per-prototype records, shared by both stages.
#ifndef CONIFER_LOD_TREE_VOLUME_GLSL
#define CONIFER_LOD_TREE_VOLUME_GLSL

#include "lib/frame.glsl"
#include "lib/tree.glsl"
#include "tree/tree_instances.glsl"
#include "lod/tree_splat.glsl"

// Every prototype's tables in one texture each (render::TreeVolumePass), so that one draw covers
// the level-4 trees of every prototype in one back-to-front stream (render/gpu_lod.hpp):
// the density and occupancy grids side by side along x (each grid's empty border cell keeps
// its neighbour's out of its trilinear reach), the light tables one above the other along z
// (each with a copy of its end rows on either side, so that filtering never reaches the
// next one), the direction tables one layer each.
layout(binding = 0) uniform sampler3D uDensity;         // (ρ_twig, ρ_wood), area per volume
layout(binding = 1) uniform sampler2DArray uDirections; // (G_twig, sky_twig, G_wood, sky_wood)(V)
layout(binding = 2) uniform sampler2DArray uOpacity;    // (A(V) tree units^2, twig share of it)
layout(binding = 3) uniform sampler3D uLight;           // (twig diffuse, twig specular, wood diffuse, wood specular)(V, L)
layout(binding = 5) uniform sampler3D uOccupancy;       // non-zero where a block of the density grid holds density (unit 4: sky occlusion)
// The same density atlas with its mips (render::kTreeDensityMips, kTreeDensityMipUnit): the
// footprint march's pre-filtered density (lib/tree.glsl treeVolumeMarchFootprint).
layout(binding = 16) uniform sampler3D uDensityMips;

// The crown's hull (render/lod_tree.hpp treeCrownHull, the record's crownRings): rings about
// the trunk's axis, (height, radius of the circumscribed TREE_CROWN_RING_POINTS-gon), lowest first. The
// proxy of a marched tree is a quad fitted around its projection (lod/tree_volume.vert), and
// a blended one's rectangle is clipped to the hull's; TREE_HULL_QUAD 0 keeps the grid box's
// rectangle alone (tests/lod/test_lod_tree draws both: the same pixels, fewer fragments).
#define TREE_HULL_QUAD 1
#define TREE_CROWN_RINGS 6
#define TREE_CROWN_RING_POINTS 8

// Per prototype (render::TreeVolumeRecordGpu, std430, 240 bytes).
struct TreeVolumeRecord {
    vec4 gridMin;        // xyz the density grid's box (tree space), w its cell size
    vec4 gridMax;        // xyz
    vec4 atlasMin;       // xyz the box whose [0, 1]^3 is the whole density atlas: the affine
    vec4 atlasMax;       // map of lib/tree.glsl's treeDensity lands on this grid's texels
    vec4 sphere;         // xyz centre (tree space), w radius
    vec4 needleDiffuse;  // xyz
    vec4 needleSpecular; // xyz
    vec4 barkDiffuse;    // xyz
    vec4 barkSpecular;   // xyz
    ivec4 occupancy;     // xyz its first block in the occupancy atlas, w density cells per block
    ivec4 blocks;        // xyz its blocks, w its layer of the direction tables
    vec4 light;          // x its first row in the light atlas (after its copied end row), y the atlas' rows, z its own
    vec4 crownRings[TREE_CROWN_RINGS / 2]; // the hull's rings 2i (xy) and 2i + 1 (zw): (height, radius)
};
// Ring i of the hull: (height, radius).
vec2 crownRing(TreeVolumeRecord r, int i) { vec4 two = r.crownRings[i / 2]; return (i & 1) == 0 ? two.xy : two.zw; }
layout(std430, binding = 23) readonly buffer TreeVolumeRecords { TreeVolumeRecord treeVolumeRecords[]; };
// Each instance's prototype (render::LodPass, resident).
layout(std430, binding = 19) readonly buffer TreeVolumePrototypes { uint treeVolumePrototypes[]; };

// lib/tree.glsl's treeLightCoord, on this prototype's rows of the light atlas.
vec3 treeLightAtlasCoord(TreeVolumeRecord r, vec3 V, vec3 L) {
    ivec3 own = ivec3(textureSize(uLight, 0).xy, int(r.light.z));
    vec3 c = treeLightCoord(V, L, own);
    return vec3(c.xy, (c.z * r.light.z + r.light.x) / r.light.y);
}

// World direction -> tree space (the inverse of treeDirToWorld).
vec3 worldDirToTree(TreeInstanceGpu t, vec3 d) {
    float c = cos(t.tintRotation.a), s = sin(t.tintRotation.a);
    return vec3(c * d.x - s * d.z, d.y, s * d.x + c * d.z);
}

// TREE_RESOLVED_PX0, TREE_RESOLVED_PX1, TREE_TINY_FILL: lod/tree_splat.glsl (the cull reads them too).

// The fragments' march stops once the eye ray's transmittance is below this: what lies behind
// can change the pixel by at most 0.1 % of its light (1/4 of an 8-bit step at full white).
#define TREE_OPAQUE_TRANSMITTANCE 1e-3

// The integrated square's light per covered area (lod/tree_volume.frag, and the splat of the
// sub-pixel trees in lod/tree_proxy.comp, which must give the same): twigs and wood mixed by the
// twig share of the coverage, their sky's part (zero without SKY_OCCLUSION) occluded by the
// prototype's mean sky visibility (skyVisibilityMean(), 1 without SKY_OCCLUSION).
vec3 treeIntegratedLight(float twigShare, vec3 twig, vec3 wood, vec3 twigSky, vec3 woodSky, vec2 skyMean) {
    return twigShare * twig + (1.0 - twigShare) * wood +
           (twigShare * skyMean.x * twigSky + (1.0 - twigShare) * skyMean.y * woodSky);
}

#endif
