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

// cos³θ of the unit direction V from a point to the eye, θ its angle to the view axis: a pixel
// there subtends p² cos³θ of solid angle, p² on the axis (p the pixel angle, viewport.z), so
// a proxy of n pixels at distance d covers n p² d² cos³θ of world area across V. The axis from
// the matrices (either depth convention), so the sun's orthographic view, its eye 100 km away
// along the axis, gets about 1.
float frameOffAxisCos3(vec3 V) {
    vec4 a = frame.inverseViewProjection * vec4(0.0, 0.0, 1.0, 1.0);
    vec4 b = frame.inverseViewProjection * vec4(0.0, 0.0, 0.5, 1.0);
    float c = clamp(abs(dot(normalize(b.xyz / b.w - a.xyz / a.w), V)), 0.05, 1.0);
    return c * c * c;
}

#endif
