#version 450 core
// Probe of the needle shader (lib/needle.glsl) for tests and `conifer probe`.
// in0 = (L.xyz, shininess), in1 = (V.xyz, radiusWorld), in2 = (axis.xyz, lengthWorld),
// in3 = (pixelAreaWorld, -, -, -).
// out0 = (needleDiffuse, needleDiffuseWeighted, needleSpecular, needleSpecularWeighted)
// out1 = (needleProjectedArea, needleOpacity, needleSpecularSeed, 0)
#include "lib/probe_io.glsl"
#include "lib/needle.glsl"
void main() {
    vec4 i0 = probeInput(0), i1 = probeInput(1), i2 = probeInput(2), i3 = probeInput(3);
    vec3 L = i0.xyz, V = i1.xyz, axis = i2.xyz;
    float n = i0.w;
    probeOutput0 = vec4(needleDiffuse(L, V, axis), needleDiffuseWeighted(L, V, axis),
                        needleSpecular(L, V, axis, n), needleSpecularWeighted(L, V, axis, n));
    probeOutput1 = vec4(needleProjectedArea(V, axis, i1.w, i2.w),
                        needleOpacity(V, axis, i1.w, i2.w, i3.x),
                        needleSpecularSeed(L, V, axis, n), 0.0);
}
