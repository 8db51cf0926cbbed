// Tree instances and the tree-space -> world transform shared by the tree passes.
// Mirrors render::TreeInstanceGpu (std430, 32 bytes). All instances of all prototypes sit in
// one buffer, sorted by prototype; a draw covers trees [uFirstTree, uFirstTree + count).
#ifndef CONIFER_TREE_INSTANCES_GLSL
#define CONIFER_TREE_INSTANCES_GLSL

struct TreeInstanceGpu {
    vec4 positionScale; // xyz foot of the trunk (world, m), w uniform scale
    vec4 tintRotation;  // rgb diffuse tint, a rotation about +Y (radians)
};

layout(std430, binding = 1) readonly buffer TreeInstances {
    TreeInstanceGpu trees[];
};

uniform int uFirstTree;   // first instance of this prototype
uniform int uItemsPerTree; // segments or needles of one tree of this prototype

// World position of tree-space point p: rotate about +Y, scale, translate.
vec3 treeToWorld(TreeInstanceGpu t, vec3 p) {
    float c = cos(t.tintRotation.a), s = sin(t.tintRotation.a);
    vec3 r = vec3(c * p.x + s * p.z, p.y, -s * p.x + c * p.z);
    return t.positionScale.xyz + t.positionScale.w * r;
}

// A direction under the same rotation (uniform scale does not change unit normals).
vec3 treeDirToWorld(TreeInstanceGpu t, vec3 d) {
    float c = cos(t.tintRotation.a), s = sin(t.tintRotation.a);
    return vec3(c * d.x + s * d.z, d.y, -s * d.x + c * d.z);
}


#endif
