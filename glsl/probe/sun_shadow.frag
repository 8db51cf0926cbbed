#version 450 core
// Probe of lib/shadow.glsl (built with SHADOWS 1; the frame and environment uniforms and the
// sun maps as a frame of the renderer left them bound). Input 0: world point P (xyz), input 1:
// unit normal N (xyz, or zero). Output 0: (visibility of sun 0, trees' transmittance, relief
// visibility, 1 inside the map).
#ifndef SHADOWS
#define SHADOWS 1
#endif
#include "lib/probe_io.glsl"
#include "lib/shadow.glsl"
void main() {
    vec3 P = probeInput(0).xyz;
    vec3 N = probeInput(1).xyz;
    vec3 s = sunShadowPosition(0, P, N);
    bool inside = all(greaterThanEqual(s.xy, vec2(0.0))) && all(lessThanEqual(s.xy, vec2(1.0)));
    probeOutput0 = inside ? vec4(sunShadowIn(uSunTransmittance[0], uSunDepth[0], 0, P, N),
                                 sunTreeTransmittanceIn(uSunTransmittance[0], 0, s), texture(uSunDepth[0], s), 1.0)
                          : vec4(1.0, 1.0, 1.0, 0.0);
}
