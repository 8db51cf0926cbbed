// The GPU-driven level frames (render/gpu_lod.hpp): what lod/cull_trees.comp,
// lod/sort_draws.comp and lod/build_draws.comp share. Mirrors render::LodPrototypeGpu and the
// layout of render::GpuLod's buffers (std430).
//
// A frame: cull_trees writes, per tree seen, one or two draws (a tree in a fade band is drawn
// at two levels) as sort keys (group, ~distance bits, draw id) in the tree's two slots (slot =
// draw id) and counts the draws of each group; sort_draws sorts the keys (a radix sort of the
// slots, render::DrawKeySort: the keys are unique, the order deterministic); build_draws turns sorted position p into draw record p and the
// indirect commands of its group. A group is one multi-draw's draws, in the order they are
// drawn (far levels first), one per program for every prototype (the programs read each tree's
// constants through its prototype: lod/lod_prototype.glsl, lod/tree_volume.glsl's records and
// atlases): 0 level 4 (the whole tree), 1 level 3 (twigs), 2 level 2 sprites, 3 level 2
// resolved cones, 4 level 1; so the sorted keys are the frame's blended draws in drawing
// order, back to front within each group across prototypes, as the CPU path orders the trees
// of one level.
#ifndef CONIFER_GPU_LOD_GLSL
#define CONIFER_GPU_LOD_GLSL

#define LOD_PROGRAMS 5
#define LOD_PROGRAM_VOLUME 0
#define LOD_PROGRAM_TWIGS 1
#define LOD_PROGRAM_SPRITES 2
#define LOD_PROGRAM_RESOLVED 3
#define LOD_PROGRAM_NEEDLES 4

// Per prototype, per frame (render::LodPrototypeGpu, 128 bytes).
struct LodPrototypeGpu {
    dvec4 limits;      // lim1, lim2, lim3 at instance scale 1 (render::resolveLodLimits), lod scale
    vec4 sphere;       // xyz centre (tree space), w radius: the tree's bounding sphere
    vec4 cone;         // x the needle cone's rim radius (tree space)
    uvec4 limitsGiven; // xyz: the scene gives lim1, lim2, lim3 (not scaled with the tree)
    uvec4 items;       // needles, wood segments, cones, twigs
    uvec4 orderFirst;  // the same kinds' first order entry in LodPass's merged buffers
    uvec4 pad;         // the array stride, a multiple of the dvec4's 32 bytes
};
layout(std430, binding = 12) readonly buffer LodPrototypes { LodPrototypeGpu prototypes[]; };

// The sort keys, 64 bits each as (high, low) words, compared as one unsigned number: the group
// in the top uGroupBits bits, then 31 bits of ~floatBits(distance) (distance >= 0: farthest
// first), then the draw id 2 instance + k in the low 33 - uGroupBits bits. Unused slots are all
// ones. render::GpuLod chooses uGroupBits so that every group fits below all ones and every
// draw id fits.
layout(std430, binding = 13) coherent buffer DrawKeys { uvec2 drawKeys[]; }; // coherent: lod/sort_draws.comp's one tile
uniform uint uGroupBits;
#define LOD_NO_KEY uvec2(0xffffffffu, 0xffffffffu)

uvec2 lodDrawKey(uint group, float distance, uint drawId) {
    uint d31 = ~floatBitsToUint(distance) & 0x7fffffffu;
    uint idBits = 33u - uGroupBits;
    return uvec2((group << (32u - uGroupBits)) | (d31 >> (uGroupBits - 1u)), (d31 << idBits) | drawId);
}
uint lodKeyGroup(uvec2 key) { return key.x >> (32u - uGroupBits); }
uint lodKeyDrawId(uvec2 key) { return key.y & ((1u << (33u - uGroupBits)) - 1u); }

// Indirect dispatch arguments of the sort and of build_draws (render::DrawKeySort), written by
// sort_draws' prepare step: word 0 the keys counted, word 1 their tiles, then entries of three
// words (groups, 1, 1): words 2-4 the sort's count and scatter passes after the first (one
// group per tile), 5-7 build_draws, 8-10 level 4's proxy fit (lod/tree_proxy.comp).
layout(std430, binding = 20) buffer SortDispatch { uint sortDispatch[]; };
// Per draw id: (instance, fade bits, wood fade bits, flags: bucket in bits 0-4, wood drawn
// bit 5, crossing the frustum bit 6).
layout(std430, binding = 14) buffer DrawInfo { uvec4 drawInfo[]; };
#define LOD_FLAG_WOOD 32u
#define LOD_FLAG_CROSSING 64u
#define LOD_FLAG_SPLAT 128u // level 4, splatted (lod/tree_splat.glsl): not in the volume draw

// The frame's counters: [0, LOD_GROUPS) draws per group (the multi-draws' counts,
// GL_PARAMETER_BUFFER), then LOD_STATS_COUNT statistics, then per prototype the draws with
// wood, then per (program, prototype) the draws (render::GpuLod::readCounters: the stats).
layout(std430, binding = 15) buffer Counters { uint counters[]; };
#define LOD_STAT_LEVEL0 0   // five: trees per (nearer) level
#define LOD_STAT_FADING 5
#define LOD_STAT_CULLED 6
#define LOD_STAT_CROSSING 7
#define LOD_STAT_DRAWS 8    // keys appended
#define LOD_STAT_SPLATS 9   // level-4 draws splatted: the first of its group (lod/tree_splat.glsl)
#define LOD_STATS_COUNT 10

uniform int uInstanceCount;
uniform int uPrototypeCount;

#define LOD_GROUPS uint(LOD_PROGRAMS)
#define LOD_STATS LOD_GROUPS
#define LOD_WOOD_COUNTS (LOD_STATS + uint(LOD_STATS_COUNT))
#define LOD_PROGRAM_COUNTS (LOD_WOOD_COUNTS + uint(uPrototypeCount))

// The group of a program's draws of prototype `proto` (above): the program's, whatever the prototype.
uint lodGroup(uint program, uint proto) { return program; }
// The program of group g.
uint lodGroupProgram(uint g) { return g; }

#endif
