#version 450 core
// GPU-driven level frames, step 2 (lod/gpu_lod.glsl): a bitonic sort of the frame's draw
// keys, ascending in (group, ~distance bits, draw id). The keys are unique (the draw id), so
// the result does not depend on the order the GPU runs the invocations in, nor on the order
// cull_trees appended them: the same frame sorts the same way on every run and every driver.
// First a prepare step (uPrepare, one invocation) sizes the dispatches to the keys appended
// (lod/gpu_lod.glsl SortDispatch); then n keys, n that power of two, in
// log2(n) (log2(n) + 1) / 2 compare-exchange steps (k, j): element i (bit j clear) against
// i + j, ascending where bit k of i is clear. render::GpuLod dispatches them as
//   uJ >= LOCAL_KEYS: one step (k, j) over all keys, in global memory;
//   uJ == 0: every step (k, j) with j < LOCAL_KEYS of the given uK (uK == 0: all the steps
//            of the runs up to LOCAL_KEYS keys), each work group on its own block of
//            LOCAL_KEYS keys in shared memory, with a barrier between steps;
// so 2^18 keys take 36 global steps and 9 block dispatches instead of 171 global steps.
#include "lod/gpu_lod.glsl"

#define LOCAL_KEYS 1024u
layout(local_size_x = 512) in; // LOCAL_KEYS / 2: one compare-exchange per invocation and step

uniform uint uK; // the size of the bitonic runs being merged (0: all runs up to LOCAL_KEYS)
uniform uint uJ; // the compare distance (0: the block's steps in shared memory)
uniform uint uKeyCount; // the keys' capacity, a power of two
uniform int uPrepare;   // 1: the prepare step

shared uvec2 block[LOCAL_KEYS];

bool keyGreater(uvec2 a, uvec2 b) { return a.x != b.x ? a.x > b.x : a.y > b.y; }

void prepare() {
    uint n = counters[LOD_STATS + LOD_STAT_DRAWS];
    uint sorted = n <= 2u ? 2u : 1u << uint(findMSB(n - 1u) + 1);
    sorted = clamp(sorted, min(uKeyCount, LOCAL_KEYS), uKeyCount);
    sortDispatch[0] = sorted;
    uint groups = (sorted + LOCAL_KEYS - 1u) / LOCAL_KEYS; // a block, or LOCAL_KEYS / 2 invocations, per group
    uint runs = uint(findMSB(uKeyCount));
    for (uint m = 0u; m <= runs; ++m) {
        sortDispatch[1u + 3u * m] = m == 0u ? (sorted >= LOCAL_KEYS ? groups : 0u) : ((1u << m) <= sorted ? groups : 0u);
        sortDispatch[2u + 3u * m] = 1u;
        sortDispatch[3u + 3u * m] = 1u;
    }
    sortDispatch[1u + 3u * (runs + 1u)] = (n + 63u) / 64u; // build_draws: local size 64
    sortDispatch[2u + 3u * (runs + 1u)] = 1u;
    sortDispatch[3u + 3u * (runs + 1u)] = 1u;
    // lod/tree_proxy.comp (local size 64): level 4's draws, the first group's.
    sortDispatch[1u + 3u * (runs + 2u)] = (counters[uint(LOD_PROGRAM_VOLUME)] + 63u) / 64u;
    sortDispatch[2u + 3u * (runs + 2u)] = 1u;
    sortDispatch[3u + 3u * (runs + 2u)] = 1u;
}

void main() {
    uint t = gl_GlobalInvocationID.x;
    if (uPrepare != 0) {
        if (t == 0u) prepare();
        return;
    }
    if (uJ > 0u) {
        if (2u * t >= sortDispatch[0]) return;
        uint i = 2u * uJ * (t / uJ) + t % uJ;
        uint l = i + uJ;
        bool ascending = (i & uK) == 0u;
        uvec2 a = drawKeys[i], b = drawKeys[l];
        if (keyGreater(a, b) == ascending) {
            drawKeys[i] = b;
            drawKeys[l] = a;
        }
        return;
    }
    // The block of this work group, in shared memory (at least LOCAL_KEYS keys sorted here).
    uint base = gl_WorkGroupID.x * LOCAL_KEYS, lt = gl_LocalInvocationID.x;
    block[lt] = drawKeys[base + lt];
    block[lt + LOCAL_KEYS / 2u] = drawKeys[base + lt + LOCAL_KEYS / 2u];
    barrier();
    uint kFirst = uK == 0u ? 2u : uK, kLast = uK == 0u ? LOCAL_KEYS : uK;
    for (uint k = kFirst; k <= kLast; k *= 2u) {
        for (uint j = min(k, LOCAL_KEYS) / 2u; j > 0u; j /= 2u) {
            uint i = 2u * j * (lt / j) + lt % j;
            uint l = i + j;
            bool ascending = ((base + i) & k) == 0u;
            uvec2 a = block[i], b = block[l];
            if (keyGreater(a, b) == ascending) {
                block[i] = b;
                block[l] = a;
            }
            barrier();
        }
    }
    drawKeys[base + lt] = block[lt];
    drawKeys[base + lt + LOCAL_KEYS / 2u] = block[lt + LOCAL_KEYS / 2u];
}
