#version 450 core
// The splatted sub-pixel trees over the frame (lod/tree_splat.frag): one quad over the bounding
// box of the pixels lod/tree_proxy.comp wrote (lod/tree_splat.glsl), from the buffer, so the
// CPU reads nothing back; none where no tree was splatted (the box left empty).
#include "lod/tree_splat.glsl"

void main() {
    uvec2 low = uvec2(treeSplatBox[0], treeSplatBox[1]), high = uvec2(treeSplatBox[2], treeSplatBox[3]);
    if (any(greaterThan(low, high))) {
        gl_Position = vec4(0.0, 0.0, 2.0, 1.0); // outside the clip volume: nothing drawn
        return;
    }
    // Corners (0, 1, 2), (2, 1, 3) of the pixels [low, high + 1).
    const int corners[6] = int[6](0, 1, 2, 2, 1, 3);
    int c = corners[gl_VertexID];
    vec2 px = vec2((c & 1) == 1 ? high.x + 1u : low.x, c >= 2 ? high.y + 1u : low.y);
    gl_Position = vec4(px / vec2(uSplatSize) * 2.0 - 1.0, 0.0, 1.0);
}
