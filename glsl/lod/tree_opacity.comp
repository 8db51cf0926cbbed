#version 450 core
// Level 4's coverage of a whole tree below a few pixels, once per prototype
// (render/lod_tree.cpp): per direction cell k (lib/tree.glsl, treeDirectionCoord), the
// integral over the image plane of the crown's opacity seen from V_k,
//   A(V) = ∫∫ (1 − T(ray)) dA   (tree units^2),
// by TREE_OPACITY_RAYS^2 parallel rays over the grid's bounding disc, marched as the proxy's
// fragments march them (treeVolumeMarch), and the twigs' share of it (24^2 rays made the
// clumping index of one direction 4-6 % off on the simple pine: the rays alias its branches). A tree drawn as a
// square of whole pixels then keeps exactly this coverage, at any size below a pixel.
// Also, for the clumping calibration (render/lod_tree.cpp), A(V) with the extinction scaled
// by each of TREE_CLUMPING_STEPS factors Ω_j = 2^((j - 4) / 2) on the twigs' share of the
// depth (the wood's left alone): clumping[k * 8 + j].
#include "lib/tree.glsl"
#include "lod/tree_elements.glsl"

#ifndef TREE_OPACITY_RAYS
#define TREE_OPACITY_RAYS 40
#endif

layout(local_size_x = 16) in;
layout(binding = 0) uniform sampler3D uDensity;
layout(binding = 1) uniform sampler2D uDirections; // (G_twig, sky_twig, G_wood, sky_wood)
layout(std430, binding = 3) writeonly buffer Result { vec4 result[]; };
layout(std430, binding = 4) writeonly buffer Clumping { float clumping[]; };
#define TREE_CLUMPING_STEPS 8
uniform ivec2 uDirSize;
uniform vec3 uGridMin;
uniform vec3 uGridMax;
uniform float uGridCell;

void main() {
    int idx = int(gl_GlobalInvocationID.x);
    if (idx >= uDirSize.x * uDirSize.y) return;
    vec3 V = treeTableDirection(idx % uDirSize.x, idx / uDirSize.x, uDirSize.x, uDirSize.y);
    TreeVolume vol = TreeVolume(uGridMin, uGridMax, uGridCell);
    vec4 g = texelFetch(uDirections, ivec2(idx % uDirSize.x, idx / uDirSize.x), 0);
    vec3 e1, e2;
    orthonormalBasis(V, e1, e2);
    vec3 centre = 0.5 * (uGridMin + uGridMax);
    float radius = 0.5 * length(uGridMax - uGridMin);
    float h = 2.0 * radius / float(TREE_OPACITY_RAYS);
    float covered = 0.0, twig = 0.0;
    float scaled[TREE_CLUMPING_STEPS];
    for (int j = 0; j < TREE_CLUMPING_STEPS; ++j) scaled[j] = 0.0;
    for (int y = 0; y < TREE_OPACITY_RAYS; ++y)
        for (int x = 0; x < TREE_OPACITY_RAYS; ++x) {
            vec3 o = centre + 2.0 * radius * V + (-radius + (float(x) + 0.5) * h) * e1 + (-radius + (float(y) + 0.5) * h) * e2;
            TreeMarch m = treeVolumeMarch(uDensity, vol, o, -V, g.xz);
            covered += 1.0 - m.transmittance;
            twig += m.twig;
            // Ω scales the twigs' depth only: level 3 draws the wood at its true coverage, not
            // clumped (the same steps, so the depths add exactly).
            float tau = -log(max(m.transmittance, 1e-30));
            float tauWood = min(-log(max(treeVolumeMarch(uDensity, vol, o, -V, vec2(0.0, g.z)).transmittance, 1e-30)), tau);
            for (int j = 0; j < TREE_CLUMPING_STEPS; ++j)
                scaled[j] += 1.0 - exp(-exp2(0.5 * float(j - 4)) * (tau - tauWood) - tauWood);
        }
    for (int j = 0; j < TREE_CLUMPING_STEPS; ++j) clumping[idx * TREE_CLUMPING_STEPS + j] = scaled[j] * h * h;
    result[idx] = vec4(covered * h * h, covered > 0.0 ? twig / covered : 1.0, 0.0, 0.0);
}
