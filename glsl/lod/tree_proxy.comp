#version 450 core
// Level 4's proxies (lod/tree_proxy.glsl), once per tree before the volume draws: records
// [uFirstSlot, uFirstSlot + count), the count from a buffer (the GPU-driven frame's level-4
// draws, counters[0] of lod/gpu_lod.glsl, or the CPU path's run, render::TreeVolumePass).
#include "lod/tree_volume.glsl"

// render::LodDrawRecord (lod/lod_items.glsl, whose other parts are the vertex stage's).
struct LodDrawRecord {
    uint instance;
    float fade;
    float woodFade;
    int clusterMaskOffset;
};
layout(std430, binding = 21) readonly buffer LodDraws { LodDrawRecord lodDraws[]; };
#include "lod/tree_proxy.glsl"

layout(local_size_x = 64) in;
layout(std430, binding = 26) readonly buffer TreeProxyCount { uint treeProxyCount; };
uniform int uFirstSlot;

void main() {
    uint i = gl_GlobalInvocationID.x;
    if (i >= treeProxyCount) return;
    uint slot = uint(uFirstSlot) + i;
    treeProxies[slot] = treeVolumeProxy(lodDraws[slot]);
}
