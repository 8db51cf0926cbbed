#version 450 core
// Level 0 (seed §4.2, the ground truth): every needle a real capped cylinder. One unit
// cylinder mesh is drawn (trees of this prototype) x (needles per tree) times; instance i is
// needle i % uItemsPerTree of tree uFirstTree + i / uItemsPerTree.
#include "lib/frame.glsl"
#include "lib/shading_common.glsl"
#include "tree/tree_instances.glsl"
#include "lib/sky_occlusion.glsl"

struct NeedleGpu {
    vec4 baseLength;     // xyz base (apex of its cone, tree space, m), w length l
    vec4 directionRadius; // xyz unit direction, w radius r
};
layout(std430, binding = 2) readonly buffer Needles {
    NeedleGpu needles[];
};

// Unit cylinder along +Y: position (cos a, y in {0, 1}, sin a), normal (cos a, 0, sin a) on
// the side and (0, -1 or +1, 0) on the caps.
layout(location = 0) in vec3 inPosition;
layout(location = 1) in vec3 inNormal;

out vec3 vPositionWorld;
out vec3 vNormalWorld;
flat out vec3 vTint;
#if SKY_OCCLUSION
out float vSkyVisible; // the sky's visibility through the crown at this vertex
#endif

void main() {
    TreeInstanceGpu tree = trees[uFirstTree + gl_InstanceID / uItemsPerTree];
    NeedleGpu n = needles[gl_InstanceID % uItemsPerTree];
    vec3 axis = n.directionRadius.xyz;
    vec3 u, w;
    orthonormalBasis(axis, u, w);
    vec3 p = n.baseLength.xyz + axis * (inPosition.y * n.baseLength.w)
           + n.directionRadius.w * (inPosition.x * u + inPosition.z * w);
    vec3 normalTree = inNormal.x * u + inNormal.y * axis + inNormal.z * w;
    vPositionWorld = treeToWorld(tree, p);
    vNormalWorld = treeDirToWorld(tree, normalTree);
    vTint = tree.tintRotation.rgb;
#if SKY_OCCLUSION
    vSkyVisible = skyVisibility(p);
#endif
    gl_Position = frame.viewProjection * vec4(vPositionWorld, 1.0);
}
