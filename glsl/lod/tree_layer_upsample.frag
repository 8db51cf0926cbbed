#version 450 core
// The reduced tree layer (render/lod_pass.hpp, docs/lod.md "The tree layer at reduced
// resolution") over the frame, premultiplied over as lod/tree_layer.frag, upsampled along the
// frame's depth edges (nearest-depth upsampling): each frame pixel takes the bilinear blend of
// the 4 layer texels around it where their depth (the farthest under each, tree_layer_depth.frag)
// matches its own, renormalised over those that match; where none does, the texel of the
// nearest depth among the 3x3 around its own texel (the 4 of a pixel just under a near ridge
// may all straddle the ridge). So a pixel of a near ridge takes texels that lie on the ridge,
// not those that straddle it and hold the crowns behind it, and the layer's coverage, a
// smooth reconstruction of its texels, is kept away from the edges. What stays: an occluder
// thinner than a texel in both directions takes the crowns behind it.
layout(binding = 6) uniform sampler2D uTreeLayer;
layout(binding = 7) uniform sampler2D uLayerDepth;
layout(binding = 8) uniform sampler2D uFrameDepth;
uniform vec2 uLayerPerFrame; // layer texels per frame pixel, each axis (<= 1)
layout(location = 0) out vec4 outColor;

// Depths match within this fraction of the nearer's (reversed Z ~ near / distance: a relative
// difference of depth is one of distance).
const float DEPTH_MATCH = 0.05;

void main() {
    ivec2 layerSize = textureSize(uTreeLayer, 0);
    float d = texelFetch(uFrameDepth, ivec2(gl_FragCoord.xy), 0).r;
    vec2 uv = gl_FragCoord.xy * uLayerPerFrame - 0.5;
    ivec2 base = ivec2(floor(uv));
    vec2 f = uv - vec2(base);
    vec4 sum = vec4(0.0);
    float weight = 0.0;
    for (int j = 0; j < 2; ++j) {
        for (int i = 0; i < 2; ++i) {
            ivec2 t = clamp(base + ivec2(i, j), ivec2(0), layerSize - 1);
            float D = texelFetch(uLayerDepth, t, 0).r;
            if (abs(D - d) <= DEPTH_MATCH * max(D, d)) {
                float w = (i == 0 ? 1.0 - f.x : f.x) * (j == 0 ? 1.0 - f.y : f.y);
                sum += w * texelFetch(uTreeLayer, t, 0);
                weight += w;
            }
        }
    }
    vec4 c;
    if (weight > 0.0) {
        c = sum / weight;
    } else {
        ivec2 own = clamp(ivec2(gl_FragCoord.xy * uLayerPerFrame), ivec2(0), layerSize - 1);
        ivec2 nearest = own;
        float nearestGap = 1e30;
        for (int j = -1; j <= 1; ++j) {
            for (int i = -1; i <= 1; ++i) {
                ivec2 t = clamp(own + ivec2(i, j), ivec2(0), layerSize - 1);
                float gap = abs(texelFetch(uLayerDepth, t, 0).r - d);
                if (gap < nearestGap) {
                    nearestGap = gap;
                    nearest = t;
                }
            }
        }
        c = texelFetch(uTreeLayer, nearest, 0);
    }
    if (c == vec4(0.0)) discard; // no crown here: the frame as it is
    outColor = c;
}
