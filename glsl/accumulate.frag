#version 450 core
// Adds one sub-pixel sample, weighted 1/N, into the accumulation target (additive blending).
uniform sampler2D uSample;
uniform float uWeight;
layout(location = 0) out vec4 outColor;
void main() {
    outColor = uWeight * texelFetch(uSample, ivec2(gl_FragCoord.xy), 0);
}
