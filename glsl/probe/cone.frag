#version 450 core
// Probe of the needle-cone shader (lib/cone.glsl) for tests and `conifer probe`.
// in0 = (L.xyz, shininess), in1 = (V.xyz, phi), in2 = (coneAxis.xyz, coverageScale).
// uConeNodes: Gauss-Legendre points per piece (4, 8, 16); 0 = the default needleConeHalf.
// out0 = front (diffuse, specular, opacity, 0), out1 = back (same),
// out2 = (needleConeOpacitySeed, needleConeSpecularSeed front, back, 0),
// out3 = needleConeComposite(front, back, coverageScale) (diffuse, specular, opacity, 0).
#include "lib/probe_io.glsl"
#include "lib/cone.glsl"
uniform int uConeNodes;
void main() {
    vec4 i0 = probeInput(0), i1 = probeInput(1), i2 = probeInput(2);
    vec3 L = i0.xyz, V = i1.xyz, axis = i2.xyz;
    float n = i0.w, phi = i1.w;
    ConeShading f, b;
    if (uConeNodes == 0) {
        f = needleConeHalf(L, V, axis, phi, n, true);
        b = needleConeHalf(L, V, axis, phi, n, false);
    } else {
        f = needleConeHalfNodes(L, V, axis, phi, n, true, uConeNodes);
        b = needleConeHalfNodes(L, V, axis, phi, n, false, uConeNodes);
    }
    ConeShading c = needleConeComposite(f, b, i2.w);
    probeOutput0 = vec4(f.diffuse, f.specular, f.opacity, 0.0);
    probeOutput1 = vec4(b.diffuse, b.specular, b.opacity, 0.0);
    probeOutput2 = vec4(needleConeOpacitySeed(V, axis, phi),
                        needleConeSpecularSeed(L, V, axis, phi, n, true),
                        needleConeSpecularSeed(L, V, axis, phi, n, false), 0.0);
    probeOutput3 = vec4(c.diffuse, c.specular, c.opacity, 0.0);
}
