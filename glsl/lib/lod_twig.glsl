// A 4-chord width average of the twig shader (lib/twig.glsl), for twigs narrower than a
// pixel: the same substitution x = sin(pi/2 t^3) as twigShadeWidthAveraged (which uses 8
// chords), with the 4-point Gauss-Legendre rule; half the cost of the 8-chord average.
// tests/lod measure its difference to the 8-chord average.
#ifndef CONIFER_LOD_TWIG_GLSL
#define CONIFER_LOD_TWIG_GLSL

#include "lib/twig.glsl"

TwigShading lodTwigShadeWidthAveraged4(vec3 L, vec3 V, vec3 twigAxis, TwigParams p) {
    TwigShading sum = TwigShading(0.0, 0.0, 0.0);
    for (int i = 0; i < 4; ++i) {
        float t = (i < 2) ? -GL4_X[1 - i] : GL4_X[i - 2];
        float wt = (i < 2) ? GL4_W[1 - i] : GL4_W[i - 2];
        float psi = 0.5 * TWIG_PI * t * t * t;
        float w = 0.5 * wt * cos(psi) * 1.5 * TWIG_PI * t * t; // 1/2 dx: mean over x in [-1, 1]
        TwigShading s = twigShade(L, V, twigAxis, sin(psi), p);
        sum.opacity += w * s.opacity;
        sum.diffuse += w * s.diffuse;
        sum.specular += w * s.specular;
    }
    return TwigShading(clamp(sum.opacity, 0.0, 1.0), max(sum.diffuse, 0.0), max(sum.specular, 0.0));
}

#endif
