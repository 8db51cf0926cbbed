#version 450 core
// Level 4's coverage of a whole tree below a few pixels, once per prototype
// (render/lod_tree.cpp): per direction cell k (lib/tree.glsl, treeDirectionCoord), the
// integral over the image plane of the crown's opacity seen from V_k,
//   A(V) = ∫∫ (1 − T(ray)) dA   (tree units^2),
// by uRays^2 parallel rays over the grid's bounding disc (render/lod_tree.hpp kTreeOpacityRays),
// marched as the proxy's fragments march them (treeVolumeMarch), and the twigs' share of it
// (too few rays alias the branches: 24^2 made the clumping index of one direction 4-6 % off
// on the simple pine). A tree drawn as a square of whole pixels then keeps exactly this
// coverage, at any size below a pixel.
// Also, for the clumping calibration (render/lod_tree.cpp), A(V) with the extinction scaled
// by each of TREE_CLUMPING_STEPS factors Ω_j = 2^((j - 4) / 2) on the twigs' share of the
// depth (the wood's left alone), and the twigs' part of it, ∫∫ Σ_steps T (1 − e^(−Δτ))
// Ω_j Δτ_twig / Δτ dA: the march with Ω G_twig takes the twigs' share at the fitted Ω, not
// at Ω = 1 (with Ω on the twigs only, that share moves with Ω: at Ω = 1 the integrated tree
// took 8-9 % less of the wood's light than the marched one, paper_5_2_204's pine).
// One invocation per direction cell and row of rays (uRays rows of uRays rays; llvmpipe
// returned too little coverage once one invocation marched 80^2 rays: a third at 96^2),
// partial sums per row, added up on the CPU: result[cell * uRays + row] = (A, twig part),
// clumping[((cell * uRays + row) * 8 + j) * 2 + {0, 1}] the same at Ω_j.
#include "lib/tree.glsl"
#include "lod/tree_elements.glsl"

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

uniform int uRays;

void main() {
    int idx = int(gl_GlobalInvocationID.x);
    int cell = idx / uRays, y = idx % uRays;
    if (cell >= uDirSize.x * uDirSize.y) return;
    vec3 V = treeTableDirection(cell % uDirSize.x, cell / uDirSize.x, uDirSize.x, uDirSize.y);
    TreeVolume vol = TreeVolume(uGridMin, uGridMax, uGridCell);
    vec4 g = texelFetch(uDirections, ivec2(cell % uDirSize.x, cell / uDirSize.x), 0);
    vec3 e1, e2;
    orthonormalBasis(V, e1, e2);
    vec3 centre = 0.5 * (uGridMin + uGridMax);
    float radius = 0.5 * length(uGridMax - uGridMin);
    float h = 2.0 * radius / float(uRays);
    float scaled[TREE_CLUMPING_STEPS], scaledTwig[TREE_CLUMPING_STEPS];
    for (int j = 0; j < TREE_CLUMPING_STEPS; ++j) scaled[j] = scaledTwig[j] = 0.0;
    for (int x = 0; x < uRays; ++x) {
        vec3 o = centre + 2.0 * radius * V + (-radius + (float(x) + 0.5) * h) * e1 + (-radius + (float(y) + 0.5) * h) * e2;
        // treeVolumeMarch's steps (lib/tree.glsl), once for every Ω_j: the twigs' depth
        // scaled, the wood's left alone (level 3 draws the wood at its true coverage).
        vec2 span = treeBoxInterval(vol.gridMin, vol.gridMax, o, -V);
        if (!(span.y > span.x)) continue;
        int steps = treeMarchSteps(span, TREE_STEP_CELLS * vol.cell);
        float ds = (span.y - span.x) / float(steps);
        float T[TREE_CLUMPING_STEPS], tw[TREE_CLUMPING_STEPS];
        for (int j = 0; j < TREE_CLUMPING_STEPS; ++j) T[j] = 1.0, tw[j] = 0.0;
        for (int k = 0; k < steps; ++k) {
            vec2 dTau = treeDensity(uDensity, vol, o - (span.x + (float(k) + 0.5) * ds) * V) * g.xz * ds;
            for (int j = 0; j < TREE_CLUMPING_STEPS; ++j) {
                float twigTau = exp2(0.5 * float(j - 4)) * dTau.x, dt = twigTau + dTau.y;
                if (dt <= 0.0) continue;
                tw[j] += T[j] * (1.0 - exp(-dt)) * twigTau / dt;
                T[j] *= exp(-dt);
            }
        }
        for (int j = 0; j < TREE_CLUMPING_STEPS; ++j) {
            scaled[j] += 1.0 - T[j];
            scaledTwig[j] += tw[j];
        }
    }
    for (int j = 0; j < TREE_CLUMPING_STEPS; ++j) {
        clumping[(idx * TREE_CLUMPING_STEPS + j) * 2] = scaled[j] * h * h;
        clumping[(idx * TREE_CLUMPING_STEPS + j) * 2 + 1] = scaledTwig[j] * h * h;
    }
    // Ω_4 = 1: the march with the unclumped factors.
    result[idx] = vec4(scaled[4] * h * h, scaledTwig[4] * h * h, 0.0, 0.0);
}
