// Sky occlusion (issue #15, "Sky light"; docs/shadows.md, Sky occlusion): the share of the
// sky's cosine-weighted light that reaches a point of a crown through the crown itself,
//     S(x) = (1/pi) ∫_{upper hemisphere} T(x, w) cos(theta) dw,
// T the transmittance along w through the prototype's level-4 medium (lib/tree.glsl: the
// density grid of level 3's coverage per volume times the direction factors G(w), clumping
// included), so the inside of a crown is darker than its rim and the light above it is 1.
// Computed once per prototype at start-up (glsl/lod/sky_visibility.comp, render/sky_occlusion)
// on a fixed grid per prototype; all prototypes' grids sit in one 3D texture, stacked along
// z, with each one's tree-space box in a small buffer indexed by the prototype.
//
// Every level multiplies its sky term kd skyAmbient <(1 + N.y)/2> by S at its tree-space
// position (the normal's cosine factor stays the unoccluded one: S is a scalar ambient
// occlusion of the uniform sky, the same factor at every level so that a tree keeps its
// light when its level changes). Level 4 weights S along its eye ray by the coverage each
// step adds (lib/tree.glsl's march, tree_volume.frag).
//
// The prototype: uSkyPrototype, set per draw with the prototype's material (render/lod_pass
// usePrototype, render/tree_pass, render/lod_tree). A GPU-driven multi-draw would read it
// from the draw's record instead; nothing else here depends on the draw.
// SKY_OCCLUSION 0 (scenes without `lights.sky.occlusion`): skyVisibility() is the constant 1.
#ifndef CONIFER_SKY_OCCLUSION_GLSL
#define CONIFER_SKY_OCCLUSION_GLSL

#ifndef SKY_OCCLUSION
#define SKY_OCCLUSION 0
#endif

#if SKY_OCCLUSION
// Mirrors render::SkyVisibilityBoxGpu (std430, 32 bytes).
struct SkyVisibilityBox {
    vec4 boxMin; // xyz tree space; w the prototype's mean S over its twigs' coverage (level 4's tiny trees)
    vec4 boxMax; // xyz tree space; w the same over its wood
};
layout(std430, binding = 9) readonly buffer SkyVisibilityBoxes {
    SkyVisibilityBox skyBoxes[];
};
// S at the cell centres of each prototype's grid (texel centres), prototype k in slices
// [k nz, (k + 1) nz), nz = depth / skyBoxes.length().
layout(binding = 4) uniform sampler3D uSkyVisibility;
#ifndef uSkyPrototype // lod/lod_prototype.glsl: the drawn tree's
uniform int uSkyPrototype;
#endif

// S at tree-space point p of the current prototype (trilinear; clamped to the grid's outer
// cell centres, so prototypes never bleed into each other and outside the box keeps the
// face's value).
float skyVisibility(vec3 pTree) {
    SkyVisibilityBox b = skyBoxes[uSkyPrototype];
    ivec3 size = textureSize(uSkyVisibility, 0);
    vec3 cells = vec3(size.xy, float(size.z / skyBoxes.length()));
    vec3 u = clamp((pTree - b.boxMin.xyz) / (b.boxMax.xyz - b.boxMin.xyz), 0.5 / cells, 1.0 - 0.5 / cells);
    u.z = (float(uSkyPrototype) + u.z) * cells.z / float(size.z);
    return texture(uSkyVisibility, u).r;
}
// S over the needles of a cone of apex `apexTree` on unit axis `axisTree` (tree space),
// needles of length lTree at angle phi to the axis, as levels 0 and 1 take it: each needle
// interpolates S between its base (the apex) and its tip (its vertices), so the cone's mean
// is half S at the apex plus half the mean at the tips (here four tips around the axis). S
// varies across a twig's radius (the level-4 medium is splatted along the elements' axes:
// at the tips' radius S is 0.55, on the axis 0.45 on the simple pine), so where it is taken
// matters: the cone's middle alone made level 2 6 % darker than levels 0 and 1.
float skyVisibilityNeedles(vec3 apexTree, vec3 axisTree, float lTree, float phi) {
    vec3 h = abs(axisTree.y) < 0.9 ? vec3(0.0, 1.0, 0.0) : vec3(1.0, 0.0, 0.0);
    vec3 e1 = normalize(cross(h, axisTree)), e2 = cross(axisTree, e1);
    vec3 c = apexTree + lTree * cos(phi) * axisTree;
    float r = lTree * sin(phi);
    return 0.5 * skyVisibility(apexTree) + 0.125 * (skyVisibility(c + r * e1) + skyVisibility(c - r * e1) +
                                                    skyVisibility(c + r * e2) + skyVisibility(c - r * e2));
}
// The prototype's mean S seen on its twigs (x) and wood (y), for trees too small to march.
vec2 skyVisibilityMean() { return vec2(skyBoxes[uSkyPrototype].boxMin.w, skyBoxes[uSkyPrototype].boxMax.w); }
#else
float skyVisibility(vec3 pTree) { return 1.0; }
float skyVisibilityNeedles(vec3 apexTree, vec3 axisTree, float lTree, float phi) { return 1.0; }
vec2 skyVisibilityMean() { return vec2(1.0); }
#endif

#endif
