#version 450 core
// The tabulated twig (lib/twig.glsl twigShadeVisible with lod/twig_table.glsl's
// twigVisibility), for one twig and one light; the caller binds the prototype's table
// (forest::twigLightTable) at TWIG_LIGHT_TABLE_BINDING. Inputs as probe/twig.frag:
//   0: (L.xyz, n)   1: (V.xyz, unused)   2: (axis.xyz, phi)   3: (N, r, l, dh)
// Outputs (unit coefficients and light, no shadowing between needles):
//   0: (opacity, diffuse, specular, 0)   tabulated twig
//   1: (opacity, diffuse, specular, 0)   the medium's width average, unshadowed
//      (twigShadeWidthAveraged with TWIG_SELF_SHADOWING 0), for comparison
#define TWIG_SELF_SHADOWING 0
#include "lib/probe_io.glsl"
#include "lod/twig_table.glsl"

void main() {
    vec4 in0 = probeInput(0), in1 = probeInput(1), in2 = probeInput(2), in3 = probeInput(3);
    vec3 L = in0.xyz, V = in1.xyz, axis = normalize(in2.xyz);
    TwigParams p = twigParams(in3.x, in3.y, in3.z, in2.w, in3.w, in0.w);
    TwigShading s = twigShadeVisible(L, V, axis, p, twigVisibility(dot(V, axis), p.coneSpacing / p.needleLength, 1.0 + 2.0 * p.needleRadius / p.twigRadius));
    probeOutput0 = vec4(s.opacity, s.diffuse, s.specular, 0.0);
    TwigShading m = twigShadeWidthAveraged(L, V, axis, p);
    probeOutput1 = vec4(m.opacity, m.diffuse, m.specular, 0.0);
}
