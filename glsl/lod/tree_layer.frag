#version 450 core
// The tree layer (render/lod_pass.hpp, docs/lod.md "The tree layer") over the frame: level 4's
// crowns, composited front to back with the "under" operator into premultiplied (colour,
// alpha), laid over what the frame holds with the "over" operator (blending ONE,
// ONE_MINUS_SRC_ALPHA), which is what drawing them back to front over the frame gives.
layout(binding = 6) uniform sampler2D uTreeLayer;
layout(location = 0) out vec4 outColor;

void main() {
    vec4 c = texelFetch(uTreeLayer, ivec2(gl_FragCoord.xy), 0);
    if (c == vec4(0.0)) discard; // no crown here: the frame as it is
    outColor = c;
}
