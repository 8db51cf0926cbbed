#version 450 core
// The sky behind everything: drawn after the terrain where it left the far plane, alpha 1. With an
// atmosphere (ATMOSPHERE 1) it is the fog at infinite distance (lib/atmosphere.glsl): the
// gradient dims as the suns set and glows around them, and the terrain fades into it.
#include "lib/frame.glsl"
#include "lib/atmosphere.glsl"
layout(location = 0) out vec4 outColor;
void main() {
    vec2 ndc = gl_FragCoord.xy / frame.viewport.xy * 2.0 - 1.0;
    vec4 world = frame.inverseViewProjection * vec4(ndc, 1.0, 1.0);
    vec3 dir = normalize(world.xyz / world.w - frame.eyeWorld.xyz);
    vec3 sky = skyBackground(dir);
#if ATMOSPHERE
    float T = exp(-atmosphereOpticalDepthToSky(frame.eyeWorld.xyz, dir, env.atmosphereColor.a, env.atmosphereParams.x));
    float day = 1.0;
    if (frame.counts.x > 0) {
        day = 0.0;
        for (int i = 0; i < frame.counts.x; ++i) day = max(day, smoothstep(-0.1, 0.35, frame.sunDirToLight[i].y));
    }
    sky = sky * (0.15 + 0.85 * day) * T + atmosphereInScatter(dir) * (1.0 - T);
#endif
    outColor = vec4(sky, 1.0);
}
