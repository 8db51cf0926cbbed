#version 450 core
// Level 4's coverage sums, once per prototype (render/lod_tree.cpp):
//   uMode 0, one invocation per direction cell k of the direction tables:
//     out[k] = (Σ_twigs C(V_k), Σ_twigs C·sky, Σ_wood C, Σ_wood C·sky);
//   uMode 1, one invocation per element i: out[i].x = its mean coverage over all the cells
//     (equal solid angles, so the plain mean is the mean over the sphere), and every
//     C_i(V_k) into perDirection[k * count + i] (the CPU composites level 3's layers from it,
//     direction by direction).
#include "lod/tree_elements.glsl"

layout(local_size_x = 64) in;
layout(std430, binding = 2) readonly buffer Elements { TreeElementGpu elements[]; };
layout(std430, binding = 3) writeonly buffer Result { vec4 result[]; };
layout(std430, binding = 4) writeonly buffer PerDirection { float perDirection[]; };
uniform int uMode;
uniform int uCount;     // elements
uniform ivec2 uDirSize; // azimuth cells, cos cells

void main() {
    int idx = int(gl_GlobalInvocationID.x);
    int cells = uDirSize.x * uDirSize.y;
    if (uMode == 0) {
        if (idx >= cells) return;
        vec3 V = treeTableDirection(idx % uDirSize.x, idx / uDirSize.x, uDirSize.x, uDirSize.y);
        vec4 sum = vec4(0.0);
        for (int i = 0; i < uCount; ++i) {
            float c = treeElementCoverage(elements[i], V);
            float sky = treeElementSky(elements[i], V);
            if (elements[i].axisKind.w > 0.5) sum.zw += vec2(c, c * sky);
            else sum.xy += vec2(c, c * sky);
        }
        result[idx] = sum;
    } else {
        if (idx >= uCount) return;
        float sum = 0.0;
        for (int k = 0; k < cells; ++k) {
            float c = treeElementCoverage(elements[idx], treeTableDirection(k % uDirSize.x, k / uDirSize.x, uDirSize.x, uDirSize.y));
            perDirection[k * uCount + idx] = c;
            sum += c;
        }
        result[idx] = vec4(sum / float(cells), 0.0, 0.0, 0.0);
    }
}
