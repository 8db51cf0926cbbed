#version 450 core
// Probe of lib/atmosphere.glsl. Input 0: eye E (xyz), density rho0 (w); input 1: point P
// (xyz), height falloff k (w); input 2: unit direction (xyz). Output 0: (optical depth E -> P,
// optical depth from E to infinity along the direction).
#include "lib/probe_io.glsl"
#include "lib/atmosphere.glsl"
void main() {
    vec4 e = probeInput(0);
    vec4 p = probeInput(1);
    vec3 dir = probeInput(2).xyz;
    probeOutput0 = vec4(atmosphereOpticalDepth(e.xyz, p.xyz, e.w, p.w),
                        atmosphereOpticalDepthToSky(e.xyz, dir, e.w, p.w), 0.0, 0.0);
}
