#version 450 core
// The fractal relief: Lambert under the scene's suns plus the sky's ambient light, with
// colour from altitude and slope (grass low, rock on steep slopes, snow high).
#include "lib/frame.glsl"
#include "lib/shadow.glsl"
#include "lib/fragment_out.glsl"
in vec3 vPositionWorld;
in vec3 vNormalWorld;
layout(location = 0) out vec4 outColor;
uniform vec2 uHeightRange;   // min, max height of the terrain
uniform float uSnowlineWorld; // snow above this altitude (metres)

vec3 terrainAlbedo(float altitude01, float heightWorld, float slope) {
    vec3 grass = vec3(0.16, 0.24, 0.07);
    vec3 meadow = vec3(0.30, 0.32, 0.12);
    vec3 rock = vec3(0.28, 0.26, 0.24);
    vec3 snow = vec3(0.85, 0.87, 0.90);
    vec3 c = mix(grass, meadow, smoothstep(0.2, 0.6, altitude01));
    c = mix(c, rock, smoothstep(0.45, 0.75, slope));
    float snowCover = smoothstep(uSnowlineWorld - 4.0, uSnowlineWorld + 4.0, heightWorld);
    return mix(c, snow, snowCover * (1.0 - smoothstep(0.6, 0.85, slope)));
}

void main() {
    vec3 n = normalize(vNormalWorld);
    float range = max(uHeightRange.y - uHeightRange.x, 1e-3);
    float altitude01 = clamp((vPositionWorld.y - uHeightRange.x) / range, 0.0, 1.0);
    float slope = 1.0 - n.y; // 0 flat, 1 vertical
    vec3 albedo = terrainAlbedo(altitude01, vPositionWorld.y, slope);
    // Uniform sky over the upper hemisphere: irradiance pi * L * (1 + n.y) / 2; albedo / pi.
    vec3 radiance = albedo * frame.skyAmbient.rgb * (0.5 + 0.5 * n.y);
    vec4 sunVisible = sunVisibility(vPositionWorld, n);
    for (int i = 0; i < frame.counts.x; ++i) {
        radiance += sunVisible[i] * albedo / 3.14159265 * frame.sunRadiance[i].rgb
                  * max(dot(n, frame.sunDirToLight[i].xyz), 0.0);
    }
    outColor = finishFragment(vec4(radiance, 1.0));
}
