// The per-tree item draws of the LOD passes: a draw covers the kind's items,
// LOD_VERTICES_PER_ITEM vertices each (1 for a cone point, glDrawArrays; 4 for a strip, drawn
// indexed as two triangles (0, 1, 2), (2, 1, 3) so that the vertex cache shades each corner
// once: 4 vertex invocations per strip instead of 6);
// vertex v belongs to item itemOrder[uOrderOffset + v / LOD_VERTICES_PER_ITEM] of tree
// uFirstTree, the order being one of the prototype's precomputed back-to-front orders
// (render/lod_pass.hpp). Not instanced: llvmpipe runs each instance of a draw through its
// vertex pipeline on its own (one SIMD lane busy for a 1-vertex point), while one draw of
// many vertices fills its 8-wide lanes: the 204-tree auto frame went 2.96 s -> 0.65 s
// (docs/speed.md).
#ifndef CONIFER_LOD_ITEMS_GLSL
#define CONIFER_LOD_ITEMS_GLSL

#include "tree/tree_instances.glsl"

#ifndef LOD_VERTICES_PER_ITEM
#define LOD_VERTICES_PER_ITEM 1
#endif

layout(std430, binding = 3) readonly buffer ItemOrder {
    uint itemOrder[];
};
uniform int uOrderOffset;

TreeInstanceGpu lodTree() { return trees[uFirstTree]; }
uint lodItem() { return itemOrder[uOrderOffset + gl_VertexID / LOD_VERTICES_PER_ITEM]; }

// Twig-cluster culling (render/lod_clusters.hpp): the cluster of each item of this kind, and
// per partly visible tree a mask of its visible clusters at uClusterMaskOffset (-1: the
// whole tree is inside the frustum, nothing to test).
layout(std430, binding = 6) readonly buffer ItemCluster { uint itemCluster[]; };
layout(std430, binding = 7) readonly buffer ClusterMask { uint clusterMask[]; };
uniform int uClusterMaskOffset;

bool lodItemCulled(uint item) {
    if (uClusterMaskOffset < 0) return false;
    uint c = itemCluster[item];
    return (clusterMask[uClusterMaskOffset + int(c >> 5u)] & (1u << (c & 31u))) == 0u;
}

// The sphere a needle cone lies in (slant l, half angle phi): centre half its axial reach past
// the apex (render::treeClusters bounds the same sphere).
void lodConeSphere(vec3 apexWorld, vec3 axisWorld, float l, float phi, out vec3 centre, out float radius) {
    centre = apexWorld + axisWorld * (0.5 * l * cos(phi));
    radius = length(vec2(0.5 * l * cos(phi), l * sin(phi)));
}

// A culled item's vertex: beyond the far plane (z > w), so its primitive is clipped whole
// and nothing of it is rasterised or shaded.
void lodCullVertex() {
    gl_Position = vec4(0.0, 0.0, 2.0, 1.0);
    gl_PointSize = 1.0;
}

// The strip corner of this vertex, c = (end c >> 1, side c & 1), of the strip 0 1 2 3
// (render::LodPass's index buffer: triangles (0, 1, 2) and (2, 1, 3) of each item).
int lodStripCorner() { return gl_VertexID % 4; }

#endif
