#version 450 core
// Fills a prototype's cone-half table (lod/cone_table.glsl) from the exact half-cone
// quadratures of lib/cone.glsl, run once at start-up: the cone level then costs a trilinear
// lookup per cone and sun instead of two quadratures (docs/lod.md).
#include "lib/cone.glsl"
#include "lod/cone_table.glsl"

#ifndef CONE_NODES
#define CONE_NODES 8
#endif

layout(local_size_x = 64) in;
layout(std430, binding = CONE_TABLE_BINDING) writeonly buffer ConeTable { vec4 coneTable[]; };
uniform float uPhi;       // needle angle to the cone axis (rad)
uniform float uShininess; // the needle material's Phong exponent

void main() {
    int idx = int(gl_GlobalInvocationID.x);
    if (idx >= CONE_TABLE_VIEW * CONE_TABLE_LIGHT * CONE_TABLE_AZIMUTH) return;
    int iv = idx % CONE_TABLE_VIEW;
    int il = (idx / CONE_TABLE_VIEW) % CONE_TABLE_LIGHT;
    int ia = idx / (CONE_TABLE_VIEW * CONE_TABLE_LIGHT);
    float thetaV = PI * (float(iv) + 0.5) / float(CONE_TABLE_VIEW);
    float thetaL = PI * float(il) / float(CONE_TABLE_LIGHT - 1);
    float dAzimuth = PI * float(ia) / float(CONE_TABLE_AZIMUTH - 1);
    // Cone frame: axis +z, V in the x-z plane (its projection along +x, as needleConeFrame's e1).
    vec3 axis = vec3(0.0, 0.0, 1.0);
    vec3 V = vec3(sin(thetaV), 0.0, cos(thetaV));
    vec3 L = vec3(sin(thetaL) * cos(dAzimuth), sin(thetaL) * sin(dAzimuth), cos(thetaL));
    ConeShading f = needleConeHalfNodes(L, V, axis, uPhi, uShininess, true, CONE_NODES);
    ConeShading b = needleConeHalfNodes(L, V, axis, uPhi, uShininess, false, CONE_NODES);
    coneTable[idx] = vec4(f.diffuse, b.diffuse, f.specular, b.specular);
}
