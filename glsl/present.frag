#version 450 core
// Presents the linear RGBA32F frame in a window: the exact sRGB encode (IEC 61966-2-1),
// the same transfer function as the PNG writer (src/image/color.hpp).
uniform sampler2D uFrame;
layout(location = 0) out vec4 outColor;
float linearToSrgb(float x) {
    x = clamp(x, 0.0, 1.0);
    return x <= 0.0031308 ? 12.92 * x : 1.055 * pow(x, 1.0 / 2.4) - 0.055;
}
void main() {
    vec4 c = texelFetch(uFrame, ivec2(gl_FragCoord.xy), 0);
    outColor = vec4(linearToSrgb(c.r), linearToSrgb(c.g), linearToSrgb(c.b), 1.0);
}
