// Per-frame uniforms of every pass; mirrors src/render/frame_uniforms.hpp (std140).
#ifndef CONIFER_FRAME_GLSL
#define CONIFER_FRAME_GLSL

#define MAX_SUNS 4

layout(std140, binding = 0) uniform FrameUniforms {
    mat4 viewProjection;
    mat4 inverseViewProjection;
    vec4 eyeWorld;
    vec4 sunDirToLight[MAX_SUNS];
    vec4 sunRadiance[MAX_SUNS];
    vec4 skyAmbient;
    vec4 skyZenith;
    vec4 skyHorizon;
    vec4 viewport;   // width, height, pixel angle (rad), tan(fov/2)
    ivec4 counts;    // x: number of suns
} frame;

// Background sky radiance seen along unit direction `dir` (world, from the eye).
vec3 skyBackground(vec3 dir) {
    float up = clamp(dir.y, 0.0, 1.0);
    return mix(frame.skyHorizon.rgb, frame.skyZenith.rgb, pow(up, 0.6));
}

#endif
