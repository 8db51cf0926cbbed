// Level 4's sub-pixel trees (docs/lod.md "The splat of the sub-pixel trees"): a tree whose
// proxy would be the one-pixel square of its integrated coverage (lod/tree_proxy.glsl) is not
// rasterised; lod/tree_proxy.comp adds it to its pixel of an accumulation buffer instead,
// and lod/tree_splat.frag lays the buffer over the frame under the other level-4 draws. Both
// the choice (lod/cull_trees.comp, which leaves these trees out of the volume draw, and
// lod/tree_proxy.comp) and the proxy's size read the same function here, on the same inputs.
#ifndef CONIFER_LOD_TREE_SPLAT_GLSL
#define CONIFER_LOD_TREE_SPLAT_GLSL

#include "lib/frame.glsl"
#include "tree/tree_instances.glsl"

// Below TREE_RESOLVED_PX0 pixels across (its bounding sphere) the tree is drawn with its
// integrated coverage (uOpacity) spread over a square of whole pixels, TREE_TINY_FILL of
// the sphere's diameter (the crown fills about that much of it); above TREE_RESOLVED_PX1 ray
// marched per pixel; blended in between. The march alone, one ray per pixel, lets a tree of
// a few pixels sparkle as it moves (1 spp, sub-pixel shifts: -20…+29 % coverage at 6 px,
// -26…+16 % at 16 px; tests/lod/test_lod_tree), the integrated square does not (±0.03 %).
#define TREE_RESOLVED_PX0 4.0
#define TREE_RESOLVED_PX1 8.0
#define TREE_TINY_FILL 0.6

// The bounding sphere's radius in pixels (its angular radius over the pixel angle), from the
// sphere in tree space: `precise`, so that the cull and the proxy fit, two programs, round it
// alike and choose the same trees.
float treeSphereRadiusPx(TreeInstanceGpu t, vec4 sphereTree, float pixelAngle) {
    precise vec3 centre = treeToWorld(t, sphereTree.xyz);
    precise float radius = t.positionScale.w * sphereTree.w;
    precise float dist = length(frame.eyeWorld.xyz - centre);
    precise float pixelWorld = pixelAngle * dist;
    precise float r = radius / pixelWorld / sqrt(max(1.0 - (radius * radius) / (dist * dist), 1e-6));
    return dist > radius ? r : 1e30;
}
// The side of the integrated square, in pixels (0: not the square, the tree is marched or blended).
float treeTinySquarePx(float radiusPx) {
    return smoothstep(TREE_RESOLVED_PX0, TREE_RESOLVED_PX1, 2.0 * radiusPx) > 0.0
               ? 0.0
               : max(1.0, floor(2.0 * TREE_TINY_FILL * radiusPx + 0.5));
}
// The trees splatted: those whose square is one pixel.
bool treeSplatted(float radiusPx) { return treeTinySquarePx(radiusPx) == 1.0; }

// The accumulation buffer (render::TreeVolumePass): per pixel of the frame, row by row,
// TREE_SPLAT_WORDS fixed-point sums (Σ τ, Σ α, Σ α c.rgb) of the trees splatted there, each term
// rounded to a multiple of 1 / TREE_SPLAT_ONE: integer atomics, so the sums are exact and do not
// depend on the order the trees come in (float atomics would). One tree adds at most
// τ = −ln(1 − 0.9999) = 9.2 and light TREE_SPLAT_MAX_LIGHT per channel; a word holds 4 096
// (2^32 / TREE_SPLAT_ONE): over 400 opaque trees in one pixel. Then the bounding box of the
// pixels written (min x, min y, max x, max y), which lod/tree_splat.vert draws over.
#define TREE_SPLAT_WORDS 5
#define TREE_SPLAT_ONE 1048576.0
#define TREE_SPLAT_MAX_ALPHA 0.9999
#define TREE_SPLAT_MAX_LIGHT 64.0
layout(std430, binding = 27) coherent buffer TreeSplats { uint treeSplats[]; };
uniform ivec2 uSplatSize; // the buffer's pixels (the viewport the proxies are fitted in)
layout(std430, binding = 28) coherent buffer TreeSplatBox { uint treeSplatBox[4]; };

uint treeSplatFixed(float v) { return uint(v * TREE_SPLAT_ONE + 0.5); }

#endif
