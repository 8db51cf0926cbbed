// Level 4's march with sky occlusion (lib/sky_occlusion.glsl; tree_volume.frag under
// SKY_OCCLUSION): lib/tree.glsl's treeVolumeMarch, plus the shares of the covered fraction
// weighted by the sky's visibility S at each step, Σ_k T_k (1 − e^(−Δτ_k)) S(x_k) Δτ_c,k / Δτ_k
// for c = twig, wood: the light of the sky that the eye sees, as every other level takes S
// at its own proxies' positions (the crown's inside, seen through its rim, is dimmer).
// A separate function so that the plain march stays as it is without occlusion.
#ifndef CONIFER_LOD_TREE_VOLUME_SKY_GLSL
#define CONIFER_LOD_TREE_VOLUME_SKY_GLSL

#include "lib/tree.glsl"
#include "lib/sky_occlusion.glsl"

struct TreeMarchSky {
    TreeMarch march;
    vec2 sky; // (twig, wood) shares of the covered fraction, times S where they are absorbed
};

// Over the stretch `span` of the ray, stopping below `stopTransmittance`, with the steps of
// lib/tree.glsl's treeVolumeMarchSpan (the eye's march: the occupied blocks only, tree_volume.frag).
// `level` > 0: lib/tree.glsl's footprint march (treeVolumeMarchFootprint), the density of mip
// `level` of `mips` with steps of 2^level cells; 0 the march above, bit for bit.
TreeMarchSky treeVolumeMarchSkySpanLevel(sampler3D density, sampler3D mips, int level, TreeVolume v, vec3 origin,
                                         vec3 dir, vec2 gain, vec2 span, float stopTransmittance) {
    TreeMarchSky m = TreeMarchSky(TreeMarch(1.0, 0.0, 0.0), vec2(0.0));
    vec2 t = span;
    if (!(t.y > t.x)) return m;
    int steps = treeMarchSteps(t, treeMarchStepLength(v, level));
    float ds = (t.y - t.x) / float(steps);
    for (int k = 0; k < steps; ++k) {
        vec3 p = origin + (t.x + (float(k) + 0.5) * ds) * dir;
        vec2 share = treeMarchAbsorb(m.march, treeDensityAt(density, mips, v, p, level) * gain * ds);
        if (any(greaterThan(share, vec2(0.0)))) m.sky += share * skyVisibility(p);
        if (m.march.transmittance < stopTransmittance) break;
    }
    return m;
}

TreeMarchSky treeVolumeMarchSkySpan(sampler3D density, TreeVolume v, vec3 origin, vec3 dir, vec2 gain, vec2 span,
                                    float stopTransmittance) {
    return treeVolumeMarchSkySpanLevel(density, density, 0, v, origin, dir, gain, span, stopTransmittance);
}

TreeMarchSky treeVolumeMarchSky(sampler3D density, TreeVolume v, vec3 origin, vec3 dir, vec2 gain) {
    return treeVolumeMarchSkySpan(density, v, origin, dir, gain, treeBoxInterval(v.gridMin, v.gridMax, origin, dir), 0.0);
}

#endif
