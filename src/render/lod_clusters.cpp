#include "render/lod_clusters.hpp"

#include "forest/twig.hpp"

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>

namespace conifer::render {

namespace {

// A sphere around a set of spheres: centre the middle of their bounding box, radius the
// farthest reach from it (not the smallest sphere, but within a few % of it for the
// elongated twigs and branch runs here, and exact to compute).
class SphereBounds {
public:
    void add(glm::dvec3 c, double r) {
        items_.push_back({c, r});
        lo_ = glm::min(lo_, c - r);
        hi_ = glm::max(hi_, c + r);
    }
    ClusterSphere sphere() const {
        if (items_.empty()) return {};
        const glm::dvec3 centre = 0.5 * (lo_ + hi_);
        double radius = 0;
        for (const auto& [c, r] : items_) radius = std::max(radius, glm::length(c - centre) + r);
        return {glm::vec3(centre), static_cast<float>(radius)};
    }

private:
    std::vector<std::pair<glm::dvec3, double>> items_;
    glm::dvec3 lo_{1e300}, hi_{-1e300};
};

} // namespace

TreeClusters treeClusters(const forest::TreeModel& tree) {
    TreeClusters out;
    const forest::NeedleCone& cone = tree.cone;
    const double l = cone.params.needleLengthWorld, phi = cone.params.needleAngleRad;
    // The sphere a cone's sprite covers (glsl/lod/cone_point.vert): centre half the axial
    // reach past the apex.
    const double coneSphereOffset = 0.5 * l * std::cos(phi);
    const double coneSphereRadius = std::hypot(0.5 * l * std::cos(phi), l * std::sin(phi));
    for (std::uint32_t t = 0; t < tree.twigs.size(); ++t) {
        const forest::TwigPlacement& twig = tree.twigs[t];
        SphereBounds b;
        // Level 1: every needle (both ends, grown by its radius).
        std::size_t needles = 0;
        for (const forest::Needle& n : forest::twigNeedles(cone, twig)) {
            b.add(n.base, n.radiusWorld);
            b.add(n.base + n.direction * n.lengthWorld, n.radiusWorld);
            ++needles;
        }
        out.needleCluster.insert(out.needleCluster.end(), needles, t);
        // Level 2: the cones' sprite spheres (as lod_pass::needleCones places them).
        const double dh = forest::twigConeSpacingWorld(cone, twig);
        for (int k = 0; k < twig.coneCount; ++k) {
            b.add(twig.base + twig.axis * ((k + 0.5) * dh + coneSphereOffset), coneSphereRadius);
            out.coneCluster.push_back(t);
        }
        // Level 3: the twig's cylinder (radius R at both ends of its axis).
        if (twig.coneCount > 0) {
            b.add(twig.base, cone.rimRadiusWorld);
            b.add(twig.base + twig.axis * (twig.coneCount * dh), cone.rimRadiusWorld);
            out.twigCluster.push_back(t);
        }
        out.spheres.push_back(b.sphere());
    }
    // Wood: runs of consecutive segments, in branchSegments' order (zero-length ones skipped).
    SphereBounds run;
    int inRun = 0;
    for (const forest::BranchSegment& s : tree.segments) {
        if (!(s.lengthWorld > 0)) continue;
        run.add(s.base, s.radiusBaseWorld);
        run.add(s.top(), s.radiusTopWorld);
        out.woodCluster.push_back(out.count());
        if (++inRun == kWoodSegmentsPerCluster) {
            out.spheres.push_back(run.sphere());
            run = SphereBounds();
            inRun = 0;
        }
    }
    if (inRun > 0) out.spheres.push_back(run.sphere());
    return out;
}

glm::vec3 treePointToWorld(const forest::TreeInstance& t, glm::vec3 p) {
    const float c = std::cos(t.rotationY), s = std::sin(t.rotationY);
    return t.position + t.scale * glm::vec3(c * p.x + s * p.z, p.y, -s * p.x + c * p.z);
}

float proxyPaddingWorld(float centreDistanceWorld, float radiusWorld, float pixelAngle) {
    return kProxyReachPixels * pixelAngle * (centreDistanceWorld + radiusWorld);
}

bool sphereInsideFrustum(const Frustum& f, glm::vec3 c, float radius) {
    for (const glm::vec4& p : f.planes)
        if (glm::dot(glm::vec3(p), c) + p.w < radius) return false;
    return true;
}

std::uint32_t clusterVisibility(const TreeClusters& clusters, const forest::TreeInstance& instance,
                                const Frustum& frustum, glm::vec3 eye, float pixelAngle,
                                std::vector<std::uint32_t>& maskOut) {
    const std::size_t first = maskOut.size();
    maskOut.resize(first + clusters.maskWords(), 0u);
    std::uint32_t culled = 0;
    for (std::uint32_t i = 0; i < clusters.count(); ++i) {
        const ClusterSphere& s = clusters.spheres[i];
        const glm::vec3 centre = treePointToWorld(instance, s.centreTree);
        const float radius = instance.scale * s.radiusTree;
        const float pad = proxyPaddingWorld(glm::length(centre - eye), radius, pixelAngle);
        if (sphereInFrustum(frustum, centre, radius + pad)) maskOut[first + i / 32] |= 1u << (i % 32);
        else ++culled;
    }
    return culled;
}

} // namespace conifer::render
