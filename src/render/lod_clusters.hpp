#pragma once
// Twig clusters: the pieces of one tree that levels 1-3 cull on their own, without GL.
//
// A tree whose bounding sphere crosses the frustum (a near tree at the edge of the image, or
// one the camera stands in) is culled cluster by cluster: each twig (its needles, its cones
// and its own volume) is one cluster, and the wood is cut into runs of kWoodSegmentsPerCluster
// consecutive segments (the turtle emits a branch's segments one after another, so a run is a
// piece of one branch). Every cluster has a bounding sphere in tree space; every item of each
// kind the cluster it belongs to. Per frame, for such a tree, clusterVisibility() writes one
// bit per cluster, which the vertex stages read (glsl/lod/lod_items.glsl) to drop the items of
// an invisible cluster before any shading. Items keep their order (the bucket orders of
// lod_pass), so a culled frame is the unculled frame, pixel for pixel (tests/lod).
#include <cstdint>
#include <vector>

#include <glm/vec3.hpp>

#include "forest/placement.hpp"
#include "forest/tree.hpp"
#include "render/lod.hpp"

namespace conifer::render {

constexpr int kWoodSegmentsPerCluster = 16;
// How far past its geometry a proxy may reach on screen: strips are widened to a pixel and
// their ends dilated alike (0.71 px at a corner), cone sprites rounded up to whole pixels.
constexpr float kProxyReachPixels = 2.0f;

struct ClusterSphere {
    glm::vec3 centreTree{0.0f};
    float radiusTree = 0;
};

struct TreeClusters {
    std::vector<ClusterSphere> spheres; // twigs first (cluster t = twig t), then wood runs
    // The cluster of each item, in the item order of render/tree_pass (explicitNeedles,
    // branchSegments) and render/lod_pass (needleCones, twigCylinders).
    std::vector<std::uint32_t> needleCluster, woodCluster, coneCluster, twigCluster;
    std::uint32_t count() const { return static_cast<std::uint32_t>(spheres.size()); }
    // uint32 words of one visibility mask.
    std::uint32_t maskWords() const { return (count() + 31u) / 32u; }
};

TreeClusters treeClusters(const forest::TreeModel& tree);

// A point of tree space in world space under `instance` (the C++ twin of treeToWorld in
// glsl/tree/tree_instances.glsl: rotation about +Y, uniform scale, translation).
glm::vec3 treePointToWorld(const forest::TreeInstance& instance, glm::vec3 pointTree);

// Appends the visibility mask of `clusters` for `instance` (bit c of word c / 32 set when
// cluster c may be seen) to `maskOut`; returns the number of clusters culled. A cluster is
// culled when its sphere, grown by proxyPaddingWorld, lies outside a plane of `frustum`.
// pixelAngle: the angle of a pixel (rad).
std::uint32_t clusterVisibility(const TreeClusters& clusters, const forest::TreeInstance& instance,
                                const Frustum& frustum, glm::vec3 eyeWorld, float pixelAngle,
                                std::vector<std::uint32_t>& maskOut);

// How far (world) past a sphere of `radiusWorld` at `centreDistanceWorld` from the eye the
// proxies may reach: kProxyReachPixels pixels at the sphere's far side.
float proxyPaddingWorld(float centreDistanceWorld, float radiusWorld, float pixelAngle);

// True when the sphere lies entirely inside every plane of the frustum (no cluster test needed).
bool sphereInsideFrustum(const Frustum& f, glm::vec3 centreWorld, float radiusWorld);

} // namespace conifer::render
