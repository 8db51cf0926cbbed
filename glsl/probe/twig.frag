#version 450 core
// `conifer probe twig`: the twig shader (lib/twig.glsl) for one twig, one light.
// Inputs (one vec4 each, per sample):
//   0: (L.xyz,    n)           L unit, to the light; n Phong exponent
//   1: (V.xyz,    chord)       V unit, to the eye; chord in [-1, 1]: that chord (x/R) only,
//                              chord outside [-1, 1] (e.g. 2): averaged over the width 2R
//   2: (axis.xyz, phi)         twig axis (unit), needle-to-axis angle in radians
//   3: (N, r, l, dh)           needles per cone, needle radius, needle length, cone spacing
// Outputs (unit diffuse and specular coefficients, unit light, self-shadowing included):
//   0: (opacity, diffuse, specular, 0)      twigShade / twigShadeWidthAveraged
//   1: (opacity, diffuse, specular, 0)      twigShadeSeedLinear (seed Eq 19-21, width average)
//   2: (opacity, diffuse, specular, 0)      first order: the sum over the cones of one period
//      of the level-2 cone (lib/cone.glsl, Eq 6/8/10) per band area 2R·dh·s_V, unshadowed
//      (width-average mode only; 0 for a single chord)
#include "lib/probe_io.glsl"
#include "lib/twig.glsl"
#include "lib/cone.glsl"

void main() {
    vec4 in0 = probeInput(0), in1 = probeInput(1), in2 = probeInput(2), in3 = probeInput(3);
    vec3 L = in0.xyz, V = in1.xyz, axis = in2.xyz;
    TwigParams p = twigParams(in3.x, in3.y, in3.z, in2.w, in3.w, in0.w);
    TwigShading s = abs(in1.w) <= 1.0 ? twigShade(L, V, axis, in1.w, p)
                                        : twigShadeWidthAveraged(L, V, axis, p);
    probeOutput0 = vec4(s.opacity, s.diffuse, s.specular, 0.0);
    TwigShading seed = twigShadeSeedLinear(L, V, axis, p);
    probeOutput1 = vec4(seed.opacity, seed.diffuse, seed.specular, 0.0);
    // Level 2: a full cone's needle area per unit l·A is N r l/π ∫ s_v dθ; one cone per dh.
    // (width-average mode only: it is the costly part of the probe)
    ConeShading cone = ConeShading(0.0, 0.0, 0.0);
    if (abs(in1.w) > 1.0) cone = needleConeFull(L, V, normalize(axis), p.coneAngle, p.specularExponent);
    float sV = max(length(cross(normalize(axis), V)), 1e-6);
    float scale = p.needlesPerCone * p.needleRadius * p.needleLength /
                  (TWIG_PI * 2.0 * p.twigRadius * p.coneSpacing * sV);
    probeOutput2 = vec4(scale * cone.opacity, scale * cone.diffuse, scale * cone.specular, 0.0);
}
