#version 450 core
// The splatted sub-pixel trees (lod/tree_splat.glsl) over the frame, under level 4's other
// draws (the sub-pixel trees are the farthest: docs/lod.md "The splat of the sub-pixel trees"),
// blended with ONE, ONE_MINUS_SRC_ALPHA. The trees of a pixel cover 1 − Π(1 − αᵢ) = 1 − e^(−Σ τᵢ)
// of it, what their one-pixel squares composited in any order cover, with the coverage-weighted
// mean of their light, Σ αᵢ cᵢ / Σ αᵢ (the over operator weights each by what the ones in
// front leave: the same where they have the same light). Each pixel's sums are zeroed here for
// the next frame: every pixel written lies in the quad (lod/tree_splat.vert).
#include "lod/tree_splat.glsl"
layout(location = 0) out vec4 outColor;

void main() {
    ivec2 pixel = ivec2(gl_FragCoord.xy);
    uint base = uint(TREE_SPLAT_WORDS) * (uint(pixel.y) * uint(uSplatSize.x) + uint(pixel.x));
    uint words[TREE_SPLAT_WORDS];
    uint written = 0u;
    for (int k = 0; k < TREE_SPLAT_WORDS; ++k) {
        words[k] = treeSplats[base + uint(k)];
        written |= words[k];
    }
    if (written == 0u) discard;
    for (int k = 0; k < TREE_SPLAT_WORDS; ++k) treeSplats[base + uint(k)] = 0u;
    float tau = float(words[0]) / TREE_SPLAT_ONE;
    vec3 light = vec3(float(words[2]), float(words[3]), float(words[4]));
    float sumAlpha = max(float(words[1]), 1.0); // 0: coverage below the sums' resolution
    float coverage = 1.0 - exp(-tau);
    outColor = vec4(light / sumAlpha * coverage, coverage);
}
