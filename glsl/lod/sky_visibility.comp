#version 450 core
// Sky visibility of one prototype (lib/sky_occlusion.glsl), once at start-up
// (render/sky_occlusion.cpp): at each cell centre x of its grid over the level-4 box,
//     S(x) = (1/pi) ∫_{y > 0} T(x, w) cos(theta) dw,
// T = exp(-tau) along w through the level-4 medium, tau marched by lib/tree.glsl's
// treeVolumeDepth with the direction factors G(w) = (G_twig, G_wood) of its direction table
// (clumping included): exactly the medium level 4 composites for the eye. The integral by
// SKY_RINGS x SKY_AZIMUTHS cosine-weighted strata (Malley: the centre of each stratum of
// the unit disc in (r^2, azimuth), lifted to the hemisphere), each stratum's azimuth shifted
// by the ring (a rotated lattice: no azimuth is sampled twice from one point).
#include "lib/tree.glsl"

#ifndef SKY_RINGS
#define SKY_RINGS 8
#endif
#ifndef SKY_AZIMUTHS
#define SKY_AZIMUTHS 16
#endif

layout(local_size_x = 32) in;
layout(binding = 0) uniform sampler3D uDensity;    // (ρ_twig, ρ_wood), area per volume
layout(binding = 1) uniform sampler2D uDirections; // (G_twig, sky_twig, G_wood, sky_wood)(w)
layout(std430, binding = 3) writeonly buffer Result { float visibility[]; };
uniform ivec3 uSize;   // cells of the sky grid
uniform vec3 uBoxMin;  // the sky grid's box (tree space)
uniform vec3 uBoxMax;
uniform vec3 uGridMin; // the density grid (lib/tree.glsl TreeVolume)
uniform vec3 uGridMax;
uniform float uGridCell;

void main() {
    int idx = int(gl_GlobalInvocationID.x);
    if (idx >= uSize.x * uSize.y * uSize.z) return;
    ivec3 c = ivec3(idx % uSize.x, (idx / uSize.x) % uSize.y, idx / (uSize.x * uSize.y));
    vec3 x = uBoxMin + (vec3(c) + 0.5) / vec3(uSize) * (uBoxMax - uBoxMin);
    TreeVolume vol = TreeVolume(uGridMin, uGridMax, uGridCell);
    float sum = 0.0;
    for (int i = 0; i < SKY_RINGS; ++i) {
        float r2 = (float(i) + 0.5) / float(SKY_RINGS);
        float sinTheta = sqrt(r2), cosTheta = sqrt(1.0 - r2);
        for (int j = 0; j < SKY_AZIMUTHS; ++j) {
            float az = 6.283185307179586 * (float(j) + 0.5 + 0.5 * float(i & 1)) / float(SKY_AZIMUTHS);
            vec3 w = vec3(sinTheta * cos(az), cosTheta, sinTheta * sin(az));
            vec2 gain = texture(uDirections, treeDirectionCoord(w)).xz;
            sum += exp(-treeVolumeDepth(uDensity, vol, x, w, gain));
        }
    }
    visibility[idx] = sum / float(SKY_RINGS * SKY_AZIMUTHS);
}
