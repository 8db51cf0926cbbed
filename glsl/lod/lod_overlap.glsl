// The per-prototype coverage tables of levels 2 and 3 (computed once at start-up on the CPU
// by exact scanlines through the explicit needles, render/lod.hpp):
//   uConeUnion:   one cone's union of projected needles per unit N r l vs cos(phi_V)
//                 (render::coneUnionTable);
//   uTwigOverlap: how much less a twig of n cones covers than n single cones, vs cos(phi_V)
//                 to the twig axis and the cone spacing dh / l (render::twigOverlapTable).
// twigUnionFraction() reads the latter exactly as render::twigUnionFraction does (tested
// there against the exact union of whole twigs).
#ifndef CONIFER_LOD_OVERLAP_GLSL
#define CONIFER_LOD_OVERLAP_GLSL

#define CONE_UNION_ENTRIES 33
#ifndef uConeUnion // lod/lod_prototype.glsl: the prototype's record
uniform float uConeUnion[CONE_UNION_ENTRIES];
#endif

float coneUnion(float cosPhiV) {
    float x = clamp(0.5 * (cosPhiV + 1.0), 0.0, 1.0) * float(CONE_UNION_ENTRIES - 1);
    int i = min(int(x), CONE_UNION_ENTRIES - 2);
    return mix(uConeUnion[i], uConeUnion[i + 1], x - float(i));
}

// render::kTwigOverlapViews, kTwigOverlapSpacings, kTwigOverlapSpacing0, kTwigOverlapMaxReach,
// kTwigOverlapMaxCones.
#define TWIG_OVERLAP_VIEWS 17
#define TWIG_OVERLAP_SPACINGS 7
#define TWIG_OVERLAP_SPACING0 0.025
#define TWIG_OVERLAP_MAX_REACH 32
#define TWIG_OVERLAP_MAX_CONES 48
#ifndef uTwigOverlap
uniform float uTwigOverlap[3 * TWIG_OVERLAP_VIEWS * TWIG_OVERLAP_SPACINGS];
#endif

// render::twigOverlapReach: the cones one cone's needles reach over at spacing row `row`.
int twigOverlapReach(float phi, int row) {
    float dhOverL = TWIG_OVERLAP_SPACING0 * exp2(float(row));
    return clamp(int(ceil(cos(phi) / dhOverL - 1e-6)), 1, TWIG_OVERLAP_MAX_REACH);
}

// render::twigOverlapFar: the far cone count of the row, where the table's marginal is taken.
int twigOverlapFar(int reach) { return clamp(4 * reach, reach + 4, TWIG_OVERLAP_MAX_CONES); }

// Union of a twig of n cones, spacing dhOverL = dh / l, over the sum of its n cones' own
// unions, seen at cos(phi_V) to the twig axis (render::twigUnionFraction): A(n) / A(1)
// piecewise linear through 1, M and F cones, then F's marginal.
float twigUnionFraction(float n, float dhOverL, float cosPhiV, float phi) {
    float x = clamp(0.5 * (cosPhiV + 1.0), 0.0, 1.0) * float(TWIG_OVERLAP_VIEWS - 1);
    float y = clamp(log2(max(dhOverL, 1e-30) / TWIG_OVERLAP_SPACING0), 0.0, float(TWIG_OVERLAP_SPACINGS - 1));
    int i = min(int(x), TWIG_OVERLAP_VIEWS - 2), j = min(int(y), TWIG_OVERLAP_SPACINGS - 2);
    float fx = x - float(i), fy = y - float(j);
    float cones = max(n, 1.0);
    float a[2];
    for (int k = 0; k < 2; ++k) {
        int e = (j + k) * TWIG_OVERLAP_VIEWS + i;
        float first = mix(uTwigOverlap[3 * e], uTwigOverlap[3 * e + 3], fx);
        float atFar = mix(uTwigOverlap[3 * e + 1], uTwigOverlap[3 * e + 4], fx);
        float more = mix(uTwigOverlap[3 * e + 2], uTwigOverlap[3 * e + 5], fx);
        int m = twigOverlapReach(phi, j + k);
        float m0 = float(m), f0 = float(twigOverlapFar(m));
        a[k] = cones >= f0 ? atFar + (cones - f0) * more
             : cones >= m0 ? first + (cones - m0) * (atFar - first) / (f0 - m0)
                           : 1.0 + (cones - 1.0) * (first - 1.0) / max(m0 - 1.0, 1.0);
    }
    return mix(a[0], a[1], fy) / cones;
}

// render::kStripOverlapWidths, kStripOverlapWidth0. Level 1's strips: the scale of each
// needle strip's alpha for which a twig's strips, blended as independent layers, cover the
// twig's exact union (render::stripOverlapTable), per needle width in pixels.
#define STRIP_OVERLAP_WIDTHS 15
#define STRIP_OVERLAP_WIDTH0 0.0078125
#ifndef uStripOverlap
uniform float uStripOverlap[STRIP_OVERLAP_WIDTHS];
#endif

// render::stripOverlapScale: linear in log2 of the width, clamped to the table.
float stripOverlapScale(float widthPixels) {
    float x = clamp(2.0 * log2(max(widthPixels, 1e-30) / STRIP_OVERLAP_WIDTH0), 0.0, float(STRIP_OVERLAP_WIDTHS - 1));
    int i = min(int(x), STRIP_OVERLAP_WIDTHS - 2);
    return mix(uStripOverlap[i], uStripOverlap[i + 1], x - float(i));
}

#endif
