// Inputs and outputs of a probe program (gl/gpu_evaluator.hpp): sample i sits at texel
// (i % 1024, i / 1024) of each input texture and of each RGBA32F output attachment.
uniform sampler2D uProbeInput0;
uniform sampler2D uProbeInput1;
uniform sampler2D uProbeInput2;
uniform sampler2D uProbeInput3;

layout(location = 0) out vec4 probeOutput0;
layout(location = 1) out vec4 probeOutput1;
layout(location = 2) out vec4 probeOutput2;
layout(location = 3) out vec4 probeOutput3;

vec4 probeInput(int k) {
    ivec2 texel = ivec2(gl_FragCoord.xy);
    if (k == 0) return texelFetch(uProbeInput0, texel, 0);
    if (k == 1) return texelFetch(uProbeInput1, texel, 0);
    if (k == 2) return texelFetch(uProbeInput2, texel, 0);
    return texelFetch(uProbeInput3, texel, 0);
}
