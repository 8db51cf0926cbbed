// The per-tree item draws of the LOD passes: a draw covers the kind's items,
// LOD_VERTICES_PER_ITEM vertices each (1 for a cone point, glDrawArrays; 4 for a strip, drawn
// indexed as two triangles (0, 1, 2), (2, 1, 3) so that the vertex cache shades each corner
// once: 4 vertex invocations per strip instead of 6);
// vertex v belongs to item itemOrder[v / LOD_VERTICES_PER_ITEM], the draw's first vertex (or
// base vertex, 4 per item) selecting one of the prototype's precomputed back-to-front orders
// (render/lod_pass.hpp), of the tree of draw record lodDraws[base instance]. Not instanced
// (one instance per draw): llvmpipe runs each instance of a draw through its vertex pipeline
// on its own (one SIMD lane busy for a 1-vertex point), while one draw of many vertices fills
// its 8-wide lanes: the 204-tree auto frame went 2.96 s -> 0.65 s (docs/speed.md).
// The same draws come from the CPU (render::LodPass::draw, a draw call per tree and kind) or
// from the GPU-driven frame (render/gpu_lod.hpp: lod/build_draws.comp writes the records and
// the indirect commands, one multi-draw per level, prototype and kind), so the vertex stages
// find their tree and items the same way in both.
#ifndef CONIFER_LOD_ITEMS_GLSL
#define CONIFER_LOD_ITEMS_GLSL

#include "lib/frame.glsl"
#include "tree/tree_instances.glsl"

#ifndef LOD_VERTICES_PER_ITEM
#define LOD_VERTICES_PER_ITEM 1
#endif

layout(std430, binding = 3) readonly buffer ItemOrder {
    uint itemOrder[];
};

// One tree drawn at one level (render::LodDrawRecord, 16 bytes).
struct LodDrawRecord {
    uint instance;         // into trees[]: the World's instances, resident (render::LodPass)
    float fade;            // the level's cross-fade weight (premultiplied output scaled by it)
    float woodFade;        // the thin wood's, drawn with this level
    int clusterMaskOffset; // >= 0: its cluster mask in clusterMask[]; -1: wholly inside the
                           // frustum; -2: crossing it, each item's cluster sphere tested here
};
layout(std430, binding = 21) readonly buffer LodDraws { LodDrawRecord lodDraws[]; };

// The draw's record: its base instance (GL_ARB_shader_draw_parameters, declared by the stage
// after its #version), or a uniform where the driver lacks it (the CPU path only).
#if LOD_DRAW_PARAMETERS
int lodDrawIndex() { return gl_BaseInstanceARB; }
#else
uniform int uLodDraw;
int lodDrawIndex() { return uLodDraw; }
#endif

LodDrawRecord lodDraw() { return lodDraws[lodDrawIndex()]; }

// The prototype's constants and first entries in the merged buffers (render::LodPass).
#include "lod/lod_prototype.glsl"
#ifndef LOD_CLUSTER_BASE
#define LOD_CLUSTER_BASE 0
#endif
TreeInstanceGpu lodTree() { return trees[lodDraw().instance]; }
uint lodItem() { return itemOrder[gl_VertexID / LOD_VERTICES_PER_ITEM]; }

// Twig-cluster culling (render/lod_clusters.hpp): the cluster of each item of this kind, and
// per partly visible tree either a mask of its visible clusters (the CPU path) or the test of
// the item's cluster sphere against the frustum here (the GPU-driven frames: no per-tree work
// on the CPU). Both cull a cluster whose sphere, grown by LOD_PROXY_REACH_PIXELS pixels at its
// far side (render::proxyPaddingWorld), is outside a plane: items of culled clusters cannot
// reach the image, so the frame is the unculled one either way.
layout(std430, binding = 6) readonly buffer ItemCluster { uint itemCluster[]; };
layout(std430, binding = 7) readonly buffer ClusterMask { uint clusterMask[]; };
layout(std430, binding = 10) readonly buffer ClusterSpheres { vec4 clusterSpheres[]; }; // tree space
uniform vec4 uFrustum[6]; // render::Frustum: (n, d), n unit, inside where dot(n, x) + d >= 0

#ifndef LOD_PROXY_REACH_PIXELS
#define LOD_PROXY_REACH_PIXELS 2.0
#endif

bool lodItemCulled(uint item) {
    LodDrawRecord d = lodDraw();
    if (d.clusterMaskOffset == -1) return false;
    uint c = itemCluster[item];
    if (d.clusterMaskOffset >= 0)
        return (clusterMask[d.clusterMaskOffset + int(c >> 5u)] & (1u << (c & 31u))) == 0u;
    TreeInstanceGpu t = trees[d.instance];
    vec4 s = clusterSpheres[LOD_CLUSTER_BASE + c];
    vec3 centre = treeToWorld(t, s.xyz);
    float radius = t.positionScale.w * s.w;
    float reach = radius + LOD_PROXY_REACH_PIXELS * frame.viewport.z * (length(centre - frame.eyeWorld.xyz) + radius);
    for (int i = 0; i < 6; ++i)
        if (dot(uFrustum[i].xyz, centre) + uFrustum[i].w < -reach) return true;
    return false;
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
