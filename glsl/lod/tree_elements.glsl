// Level 4's start-up integration (render/lod_tree.cpp runs glsl/lod/tree_*.comp once per
// prototype): the elements that level 3 draws, as level 3 sees them.
//   twig (kind 0): a strip whose coverage is the twig's true union C(V) =
//       twigUnionFraction(n, dh/l, cos φ_V) · n · coneUnion(cos φ_V) · N r l
//     (glsl/lod/twig_light.glsl, lodTwigUnionGain: the same tables, lod/lod_overlap.glsl) and
//     whose light per covered area is the width-averaged twig shader over its opacity;
//   wood (kind 1): a thin segment, coverage its projected area (seed Eq 5 without caps), light
//     the needle shader on the bark (Eq 1, 3), as glsl/lod/needle_strip.frag below a pixel.
// Tree space, instance scale 1 (the light per covered area does not change with the scale,
// the coverage scales with its square).
#ifndef CONIFER_LOD_TREE_ELEMENTS_GLSL
#define CONIFER_LOD_TREE_ELEMENTS_GLSL

#include "lib/needle.glsl"
#include "lib/lod_shading.glsl"
#include "lod/lod_overlap.glsl"

// render::TreeElementGpu (std430, 48 bytes).
struct TreeElementGpu {
    vec4 baseLength; // xyz base (tree space), w axis length (n dh for a twig)
    vec4 axisKind;   // xyz unit axis, w 0 twig, 1 wood
    vec4 params;     // twig: x cone count n, y cone spacing dh; wood: x mean radius
};

#ifndef uNeedles
uniform vec4 uNeedles; // N, r, l, phi (tree space)
#endif

// The element's coverage seen from unit direction V (area, tree units^2).
float treeElementCoverage(TreeElementGpu e, vec3 V) {
    vec3 a = e.axisKind.xyz;
    // Wood: the lateral area only, as level 3 draws it (glsl/lod/strip.vert: a branch's
    // segments show no caps between them).
    if (e.axisKind.w > 0.5) return 2.0 * e.params.x * e.baseLength.w * length(cross(a, V));
    float cv = dot(V, a);
    float n = max(e.params.x, 1.0), l = uNeedles.z;
    return twigUnionFraction(n, e.params.y / l, cv, uNeedles.w) * n * coneUnion(cv) * uNeedles.x * uNeedles.y * l;
}

// Level 3's sky term per covered area (lib/lod_shading.glsl).
float treeElementSky(TreeElementGpu e, vec3 V) {
    return e.axisKind.w > 0.5 ? lodNeedleSkyFactor(V, e.axisKind.xyz) : lodConeSkyFactor(V, e.axisKind.xyz, uNeedles.w);
}

// The direction of cell (ia, ic) of the direction tables (lib/tree.glsl, treeDirectionCoord).
vec3 treeTableDirection(int ia, int ic, int na, int nc) {
    float c = -1.0 + 2.0 * (float(ic) + 0.5) / float(nc), s = sqrt(max(1.0 - c * c, 0.0));
    float az = 2.0 * PI * (float(ia) + 0.5) / float(na);
    return vec3(s * cos(az), c, s * sin(az));
}

#endif
