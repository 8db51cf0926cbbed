#version 450 core
// The reduced tree layer's depth (render/lod_pass.hpp, docs/lod.md "The tree layer at reduced
// resolution"): for each layer texel the farthest of the frame's opaque depths (terrain, sky,
// the wood drawn before) under it. Farthest, so that a crown visible at any of the texel's
// frame pixels is drawn into it (nearest would drop the crowns seen beside a near edge: a
// halo of missing trees); the composite then keeps those behind a nearer frame pixel off it.
// Reversed Z: the farthest depth is the smallest.
layout(binding = 7) uniform sampler2D uFrameDepth;
uniform vec2 uFramePerLayer; // frame pixels per layer texel, each axis (>= 1)

void main() {
    ivec2 frameSize = textureSize(uFrameDepth, 0);
    // The frame pixels that the texel's footprint [i r, (i + 1) r) touches.
    vec2 lo = floor((gl_FragCoord.xy - 0.5) * uFramePerLayer);
    vec2 hi = ceil((gl_FragCoord.xy + 0.5) * uFramePerLayer) - 1.0;
    ivec2 a = clamp(ivec2(lo), ivec2(0), frameSize - 1);
    ivec2 b = clamp(ivec2(hi), ivec2(0), frameSize - 1);
    float farthest = 1.0;
    for (int y = a.y; y <= b.y; ++y)
        for (int x = a.x; x <= b.x; ++x) farthest = min(farthest, texelFetch(uFrameDepth, ivec2(x, y), 0).r);
    gl_FragDepth = farthest;
}
