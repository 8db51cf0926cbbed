// The twig level's light table of one prototype (forest::twigLightTable, ray cast once from
// its explicit needles at start-up, render/lod_pass binds it): per view φ_V from the twig axis
// and cone spacing dh / l, the twig's view depth and which needle azimuths the eye sees.
// twigVisibility() interpolates it bilinearly for lib/twig.glsl's twigShadeVisible.
// The defines are forest::kTwigLight* (tests/twig checks that both sides agree).
#ifndef CONIFER_LOD_TWIG_TABLE_GLSL
#define CONIFER_LOD_TWIG_TABLE_GLSL

#define TWIG_LIGHT_BINS 32
#define TWIG_LIGHT_VIEWS 49
#define TWIG_LIGHT_SPACINGS 17
#define TWIG_LIGHT_SPACING0 0.025
#define TWIG_LIGHT_STRIDE (1 + 5 * TWIG_LIGHT_BINS)
#define TWIG_LIGHT_TABLE_BINDING 8
#define TWIG_VISIBILITY_TABLE 1
#ifndef TWIG_LIGHT_TABLE_BASE // lod/lod_prototype.glsl: the prototype's first word
#define TWIG_LIGHT_TABLE_BASE 0
#endif

#include "lib/twig.glsl"

layout(std430, binding = TWIG_LIGHT_TABLE_BINDING) readonly buffer TwigLightTable { float twigLightTable[]; };

// cosPhiV = V · axis; dhOverL = the twig's cone spacing over the needle length; edge = 1 + 2r/R
// (the band's edge over R: the tips' caps).
TwigVisibility twigVisibility(float cosPhiV, float dhOverL, float edge) {
    float phiV = acos(clamp(cosPhiV, -1.0, 1.0));
    // The view nodes are at φ_V(t) = π t − sin(2π t)/3 (forest::twigLightViewAngle): t by Newton
    // (4 steps from φ_V/π: within 1e-9, φ_V' in [π/3, 5π/3]).
    float t = phiV / TWIG_PI;
    for (int k = 0; k < 4; ++k) {
        t -= (TWIG_PI * t - sin(2.0 * TWIG_PI * t) / 3.0 - phiV) / (TWIG_PI - (2.0 * TWIG_PI / 3.0) * cos(2.0 * TWIG_PI * t));
    }
    float x = clamp(t, 0.0, 1.0) * float(TWIG_LIGHT_VIEWS - 1);
    float y = clamp(2.0 * log2(max(dhOverL, 1e-30) / TWIG_LIGHT_SPACING0), 0.0, float(TWIG_LIGHT_SPACINGS - 1));
    int i = min(int(x), TWIG_LIGHT_VIEWS - 2), j = min(int(y), TWIG_LIGHT_SPACINGS - 2);
    float fx = x - float(i), fy = y - float(j);
    TwigVisibility vis;
    vis.entry[0] = TWIG_LIGHT_TABLE_BASE + (j * TWIG_LIGHT_VIEWS + i) * TWIG_LIGHT_STRIDE;
    vis.entry[1] = vis.entry[0] + TWIG_LIGHT_STRIDE;                    // next view
    vis.entry[2] = vis.entry[0] + TWIG_LIGHT_VIEWS * TWIG_LIGHT_STRIDE; // next spacing
    vis.entry[3] = vis.entry[2] + TWIG_LIGHT_STRIDE;
    vis.weight[0] = (1.0 - fx) * (1.0 - fy);
    vis.weight[1] = fx * (1.0 - fy);
    vis.weight[2] = (1.0 - fx) * fy;
    vis.weight[3] = fx * fy;
    // The view depth D = −ln(1 − opacity / edge)·sin φ_V is smooth in φ_V; the opacity is not.
    float depth = 0.0;
    for (int k = 0; k < 4; ++k) depth += vis.weight[k] * twigLightTable[vis.entry[k]];
    vis.opacity = edge * (1.0 - exp(-max(depth, 0.0) / max(sin(phiV), 1e-6)));
    return vis;
}

// lib/twig.glsl's accessor: the cell's share, interpolated like the depth (the shares of the
// four entries each sum to 1, so do theirs).
float twigVisibleShare(TwigVisibility vis, int cell) {
    float share = 0.0;
    for (int k = 0; k < 4; ++k) share += vis.weight[k] * twigLightTable[vis.entry[k] + 1 + cell];
    return share;
}

#endif
