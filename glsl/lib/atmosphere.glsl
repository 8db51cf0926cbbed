// Aerial perspective (README, Aerial perspective): an exponential-height fog of extinction
// sigma(y) = rho0 exp(-k y) per metre at altitude y (scene key atmosphere). Along a segment
// from the eye E to a point P, with s = |P - E| and x = k (P.y - E.y),
//   tau = int_0^s sigma dt = rho0 s exp(-k E.y) (1 - exp(-x)) / x
// (tested against quadrature, tests/shadow); the point keeps exp(-tau) of its radiance and
// gains the in-scattered light inScatter(dir) (1 - exp(-tau)). The sky is the same at infinite
// distance, so terrain and trees fade into it at the horizon.
// ATMOSPHERE 0 (scenes without it): nothing is computed.
#ifndef CONIFER_ATMOSPHERE_GLSL
#define CONIFER_ATMOSPHERE_GLSL

#ifndef ATMOSPHERE
#define ATMOSPHERE 0
#endif

#include "lib/environment.glsl"

// (1 - exp(-x)) / x, its series near 0 (float loses it below |x| ~ 1e-3).
float atmosphereSegmentGain(float x) {
    if (abs(x) < 1e-3) return 1.0 - 0.5 * x + x * x / 6.0;
    return (1.0 - exp(-clamp(x, -80.0, 80.0))) / x;
}

// Optical depth of the fog from E to P (above).
float atmosphereOpticalDepth(vec3 E, vec3 P, float density, float falloff) {
    float s = length(P - E);
    float x = falloff * (P.y - E.y);
    return density * s * exp(-clamp(falloff * E.y, -80.0, 80.0)) * atmosphereSegmentGain(x);
}

// Optical depth from E to infinity along unit dir (dir.y > 0 with k > 0; else unbounded).
float atmosphereOpticalDepthToSky(vec3 E, vec3 dir, float density, float falloff) {
    float dy = falloff * dir.y;
    if (dy <= 1e-6) return 1e30;
    return density * exp(-clamp(falloff * E.y, -80.0, 80.0)) / dy;
}

// The light the fog scatters towards the eye along unit dir: the scene's colour, dimmed as
// the suns set, with a forward-scattering glow around each sun.
vec3 atmosphereInScatter(vec3 dir) {
    vec3 c = vec3(0.0);
    float day = 0.0;
    for (int i = 0; i < frame.counts.x; ++i) {
        vec3 L = frame.sunDirToLight[i].xyz;
        day = max(day, smoothstep(-0.1, 0.35, L.y));
        float glow = pow(max(dot(dir, L), 0.0), 12.0);
        c += frame.sunRadiance[i].rgb * (0.04 * glow);
    }
    if (frame.counts.x == 0) day = 1.0;
    return env.atmosphereColor.rgb * (0.15 + 0.85 * day) + c;
}

#if ATMOSPHERE
// A premultiplied fragment (radiance, coverage) at world point P seen from the eye.
vec4 aerialPerspective(vec4 premultiplied, vec3 P) {
    vec3 E = frame.eyeWorld.xyz;
    float T = exp(-atmosphereOpticalDepth(E, P, env.atmosphereColor.a, env.atmosphereParams.x));
    vec3 dir = normalize(P - E);
    return vec4(premultiplied.rgb * T + atmosphereInScatter(dir) * (premultiplied.a * (1.0 - T)), premultiplied.a);
}
#endif

#endif
