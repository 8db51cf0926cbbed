#version 450 core
// The sky behind everything: drawn first, at the far plane, with alpha 1.
#include "lib/frame.glsl"
layout(location = 0) out vec4 outColor;
void main() {
    vec2 ndc = gl_FragCoord.xy / frame.viewport.xy * 2.0 - 1.0;
    vec4 world = frame.inverseViewProjection * vec4(ndc, 1.0, 1.0);
    vec3 dir = normalize(world.xyz / world.w - frame.eyeWorld.xyz);
    outColor = vec4(skyBackground(dir), 1.0);
}
