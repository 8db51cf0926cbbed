// The per-tree item draws of the LOD passes: instance i of a draw is item
// itemOrder[uOrderOffset + i % uItemsPerTree] of tree uFirstTree + i / uItemsPerTree, the order
// being one of the prototype's precomputed back-to-front orders (render/lod_pass.hpp).
#ifndef CONIFER_LOD_ITEMS_GLSL
#define CONIFER_LOD_ITEMS_GLSL

#include "tree/tree_instances.glsl"

layout(std430, binding = 3) readonly buffer ItemOrder {
    uint itemOrder[];
};
uniform int uOrderOffset;

TreeInstanceGpu lodTree() { return trees[uFirstTree + gl_InstanceID / uItemsPerTree]; }
uint lodItem() { return itemOrder[uOrderOffset + gl_InstanceID % uItemsPerTree]; }

#endif
