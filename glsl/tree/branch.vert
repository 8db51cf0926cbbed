#version 450 core
// Trunk and branches (level 0): each BranchSegment a tapered capped cylinder. One unit
// cylinder mesh is drawn (trees of this prototype) x (segments per tree) times.
#include "lib/frame.glsl"
#include "lib/shading_common.glsl"
#include "tree/tree_instances.glsl"
#include "lib/sky_occlusion.glsl"

struct SegmentGpu {
    vec4 baseLength;    // xyz base (tree space, m), w length
    vec4 axisRadiusBase; // xyz unit axis, w radius at the base
    vec4 radiusTop;     // x radius at the top
};
layout(std430, binding = 2) readonly buffer Segments {
    SegmentGpu segments[];
};

layout(location = 0) in vec3 inPosition;
layout(location = 1) in vec3 inNormal;

out vec3 vPositionWorld;
out vec3 vNormalWorld;
flat out vec3 vTint;
#if SKY_OCCLUSION
out float vSkyVisible; // the sky's visibility through the crown at this vertex
#endif
out float vHeightTree; // tree-space height, for the bark's colour (lib/bark.glsl)

void main() {
    TreeInstanceGpu tree = trees[uFirstTree + gl_InstanceID / uItemsPerTree];
    SegmentGpu s = segments[gl_InstanceID % uItemsPerTree];
    vec3 axis = s.axisRadiusBase.xyz;
    float len = s.baseLength.w;
    float r0 = s.axisRadiusBase.w, r1 = s.radiusTop.x;
    vec3 u, w;
    orthonormalBasis(axis, u, w);
    vec3 radial = inPosition.x * u + inPosition.z * w;
    vec3 p = s.baseLength.xyz + axis * (inPosition.y * len) + mix(r0, r1, inPosition.y) * radial;
    // The side of a frustum leans outwards by the taper: normal ∝ radial + axis (r0 - r1)/len.
    vec3 normalTree = (inNormal.y != 0.0) ? inNormal.y * axis
                                          : normalize(radial + axis * ((r0 - r1) / max(len, 1e-9)));
    vHeightTree = p.y;
    vPositionWorld = treeToWorld(tree, p);
    vNormalWorld = treeDirToWorld(tree, normalTree);
    vTint = tree.tintRotation.rgb;
#if SKY_OCCLUSION
    vSkyVisible = skyVisibility(p);
#endif
    gl_Position = frame.viewProjection * vec4(vPositionWorld, 1.0);
}
