#version 450 core
// GPU-driven level frames, step 2 (lod/gpu_lod.glsl): one pass (k, j) of a bitonic sort of
// the frame's draw keys, ascending in (group, ~distance bits, draw id). The keys are unique
// (the draw id), so the result does not depend on the order the GPU runs the invocations in:
// the same frame sorts the same way on every run and every driver. render::GpuLod dispatches
// the log2(n) (log2(n) + 1) / 2 passes of n keys, n a power of two; invocation t compares
// element i (bit j clear) with i + j.
#include "lod/gpu_lod.glsl"

layout(local_size_x = 64) in;

uniform uint uK; // the size of the bitonic runs being merged
uniform uint uJ; // the compare distance
uniform uint uKeyCount;

bool keyGreater(uvec4 a, uvec4 b) {
    if (a.x != b.x) return a.x > b.x;
    if (a.y != b.y) return a.y > b.y;
    return a.z > b.z;
}

void main() {
    uint t = gl_GlobalInvocationID.x;
    if (2u * t >= uKeyCount) return;
    uint i = 2u * uJ * (t / uJ) + t % uJ;
    uint l = i + uJ;
    bool ascending = (i & uK) == 0u;
    uvec4 a = drawKeys[i], b = drawKeys[l];
    if (keyGreater(a, b) == ascending) {
        drawKeys[i] = b;
        drawKeys[l] = a;
    }
}
