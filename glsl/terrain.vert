#version 450 core
#include "lib/frame.glsl"
layout(location = 0) in vec3 inPosition;
layout(location = 1) in vec3 inNormal;
out vec3 vPositionWorld;
out vec3 vNormalWorld;
void main() {
    vPositionWorld = inPosition;
    vNormalWorld = inNormal;
    gl_Position = frame.viewProjection * vec4(inPosition, 1.0);
}
