#version 450 core
// Level 2: the cone's colour, shaded per cone in lod/cone_point.vert (premultiplied).
#include "lib/fragment_out.glsl"
flat in vec4 vColor;
layout(location = 0) out vec4 outColor;

// The fog was applied per cone in lod/cone_point.vert.
void main() { outColor = finishFragmentFogged(vColor); }
