#version 450 core
// GPU-driven level frames, step 3 (lod/gpu_lod.glsl): sorted position p becomes draw record p
// (lod/lod_items.glsl) and the indirect commands of its group, at its place in the group's
// section of the command buffers: a group's commands are its draws back to front, as one
// glMultiDraw*IndirectCount draws them (render::GpuLod). Per draw: the wood (every level but
// level 4; a zero count where the tree's wood is drawn with its other level) and the level's
// items; level 4: one command covering all its trees of every prototype (4 vertices per tree,
// the records consecutive, back to front), the CPU path's batching of consecutive level-4 trees. One invocation
// per key appended (the sort's prepare step sizes the dispatch).
#include "lod/gpu_lod.glsl"

layout(local_size_x = 64) in;

// Per instance, resident: its prototype (render::LodPass, lod/lod_prototype.glsl).
layout(std430, binding = 19) readonly buffer TreePrototypes { uint treePrototypes[]; };

// render::LodDrawRecord (lod/lod_items.glsl)
struct LodDrawRecord {
    uint instance;
    float fade;
    float woodFade;
    int clusterMaskOffset;
};
layout(std430, binding = 21) writeonly buffer LodDraws { LodDrawRecord lodDraws[]; };
// DrawElementsIndirectCommand (count, instanceCount, firstIndex, baseVertex, baseInstance):
// sections of uInstanceCount commands, wood of programs 1-4, then the items of programs 1, 3
// and 4, each its group's draws of every prototype in order: the base vertex selects the
// prototype's bucket order in LodPass's merged buffers (LodPrototypeGpu::orderFirst).
layout(std430, binding = 16) writeonly buffer ElementCommands { uint elementCommands[]; };
// DrawArraysIndirectCommand (count, instanceCount, first, baseInstance): level 2's sprites.
layout(std430, binding = 17) writeonly buffer ArrayCommands { uint arrayCommands[]; };
// Level 4: one DrawElementsIndirectCommand.
layout(std430, binding = 18) writeonly buffer VolumeCommands { uint volumeCommands[]; };

uniform int uClusterCulling; // crossing trees test their items' clusters (lod_items.glsl)
// Level 4 into the tree layer (render/lod_pass.hpp): 0, one command over its trees back to
// front; n > 0, its records front to back and n commands, slice k the trees
// [f (2^k - 1), f (2^(k+1) - 1)) of the nearest, f = uVolumeFirstSlice, the last one all the rest.
uniform int uVolumeSlices;
uniform int uVolumeFirstSlice;

void elementCommand(uint index, uint count, uint baseVertex, uint baseInstance) {
    elementCommands[5u * index] = count;
    elementCommands[5u * index + 1u] = 1u;
    elementCommands[5u * index + 2u] = 0u;
    elementCommands[5u * index + 3u] = baseVertex;
    elementCommands[5u * index + 4u] = baseInstance;
}

void main() {
    uint p = gl_GlobalInvocationID.x;
    if (p >= counters[LOD_STATS + LOD_STAT_DRAWS]) return;
    uvec2 key = drawKeys[p];
    uint g = lodKeyGroup(key);
    uint program = lodGroupProgram(g);
    uint start = 0u;
    for (uint h = 0u; h < g; ++h) start += counters[h];
    uint local = p - start;
    uvec4 info = drawInfo[lodKeyDrawId(key)];
    bool crossing = (info.w & LOD_FLAG_CROSSING) != 0u;
    LodDrawRecord record = LodDrawRecord(info.x, uintBitsToFloat(info.y), uintBitsToFloat(info.z),
                                         crossing && uClusterCulling != 0 ? -2 : -1);
    if (program == uint(LOD_PROGRAM_VOLUME)) {
        // The splatted trees (lod/tree_splat.glsl) are the group's first S draws (keyed as if
        // 2^64 times farther): their records are written for the proxy fit, which splats them
        // (flagged: lod/tree_proxy.comp), and the commands cover the other n - S only.
        if ((info.w & LOD_FLAG_SPLAT) != 0u) record.clusterMaskOffset = -3;
        uint total = counters[g], splats = counters[LOD_STATS + LOD_STAT_SPLATS];
        uint n = total - splats;
        if (uVolumeSlices <= 0) {
            lodDraws[p] = record;
            if (local == 0u) {
                volumeCommands[0] = 6u * n;
                volumeCommands[1] = 1u;
                volumeCommands[2] = 0u;
                volumeCommands[3] = 0u;
                volumeCommands[4] = p + splats;
            }
            return;
        }
        lodDraws[start + total - 1u - local] = record; // front to back: the splatted ones last
        if (local == 0u) {
            uint first = 0u, size = uint(uVolumeFirstSlice);
            for (int k = 0; k < uVolumeSlices; ++k) {
                uint end = k == uVolumeSlices - 1 ? n : min(n, first + size);
                uint count = end > first ? end - first : 0u;
                volumeCommands[5 * k] = 6u * count;
                volumeCommands[5 * k + 1] = 1u;
                volumeCommands[5 * k + 2] = 0u;
                volumeCommands[5 * k + 3] = 0u;
                volumeCommands[5 * k + 4] = start + min(first, n);
                first += size;
                size *= 2u;
            }
        }
        return;
    }
    lodDraws[p] = record;
    LodPrototypeGpu pr = prototypes[treePrototypes[info.x]];
    uint N = uint(uInstanceCount), slot = local, bucket = info.w & 31u;
    // A kind's order for bucket b: entries orderFirst + b * items (lod/lod_items.glsl).
    uint wood = pr.items.y;
    elementCommand((program - 1u) * N + slot, (info.w & LOD_FLAG_WOOD) != 0u ? 6u * wood : 0u,
                   4u * (pr.orderFirst.y + bucket * wood), p);
    if (program == uint(LOD_PROGRAM_SPRITES)) {
        uint cones = pr.items.z;
        arrayCommands[4u * slot] = cones;
        arrayCommands[4u * slot + 1u] = 1u;
        arrayCommands[4u * slot + 2u] = pr.orderFirst.z + bucket * cones;
        arrayCommands[4u * slot + 3u] = p;
        return;
    }
    uint items = program == uint(LOD_PROGRAM_TWIGS) ? pr.items.w : program == uint(LOD_PROGRAM_RESOLVED) ? pr.items.z : pr.items.x;
    uint first = program == uint(LOD_PROGRAM_TWIGS) ? pr.orderFirst.w : program == uint(LOD_PROGRAM_RESOLVED) ? pr.orderFirst.z : pr.orderFirst.x;
    uint section = program == uint(LOD_PROGRAM_TWIGS) ? 4u : program == uint(LOD_PROGRAM_RESOLVED) ? 5u : 6u;
    elementCommand(section * N + slot, 6u * items, 4u * (first + bucket * items), p);
}
