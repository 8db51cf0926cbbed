#include "render/lod.hpp"

#include "core/error.hpp"

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <numeric>

namespace conifer::render {

double meanTwigLengthWorld(const forest::TreeModel& tree) {
    if (tree.twigs.empty()) return 0;
    double sum = 0;
    for (const forest::TwigPlacement& t : tree.twigs)
        sum += t.coneCount * forest::twigConeSpacingWorld(tree.cone, t);
    return sum / static_cast<double>(tree.twigs.size());
}

LodLimits defaultLodLimits(const forest::TreeModel& tree, double pixelAngleRad) {
    const double pixel = std::max(pixelAngleRad, 1e-9);
    LodLimits l;
    l.lim1World = 2.0 * tree.cone.rimRadiusWorld / pixel;
    // A twig shorter than its cone is wide (no twig of cones to speak of): keep level 2 to
    // where the cone itself is a pixel.
    l.lim2World = std::max(meanTwigLengthWorld(tree), 2.0 * tree.cone.rimRadiusWorld) / pixel;
    return l;
}

LodLimits resolveLodLimits(const scene::LodSettings& lod, const forest::TreeModel& tree,
                           double pixelAngleRad) {
    LodLimits l = defaultLodLimits(tree, pixelAngleRad);
    if (lod.lim1World > 0) l.lim1World = lod.lim1World;
    if (lod.lim2World > 0) l.lim2World = lod.lim2World;
    l.lim2World = std::max(l.lim2World, l.lim1World);
    return l;
}

LodChoice chooseLevel(double d, const LodLimits& limits, double fadeBand) {
    const double band = std::clamp(fadeBand, 0.0, 1.0);
    LodChoice c;
    // Which limit is the next one outwards, and its band [lim (1 - band), lim).
    auto fade = [&](double lim, int nearLevel, int farLevel) {
        c.nearLevel = nearLevel;
        c.farLevel = farLevel;
        const double start = lim * (1.0 - band);
        if (d >= lim) {
            c.nearLevel = farLevel;
            c.weightFar = 0;
        } else if (band > 0 && d > start) {
            c.weightFar = static_cast<float>((d - start) / (lim - start));
        } else {
            c.farLevel = nearLevel;
        }
    };
    if (d < limits.lim1World) {
        fade(limits.lim1World, 1, 2);
    } else {
        fade(limits.lim2World, 2, 3);
    }
    if (c.weightFar == 0) c.farLevel = c.nearLevel;
    return c;
}

int parseLodLevel(const std::string& text, const std::string& where) {
    if (text == "auto") return kLodLevelAuto;
    if (text.size() == 1 && text[0] >= '0' && text[0] <= '3') return text[0] - '0';
    throw InputError(where, "expected auto, 0, 1, 2 or 3, got '" + text + "'");
}

Frustum frustumOf(const glm::mat4& m) {
    // Rows of the matrix (glm is column-major: m[col][row]).
    auto row = [&](int r) { return glm::vec4(m[0][r], m[1][r], m[2][r], m[3][r]); };
    const glm::vec4 r0 = row(0), r1 = row(1), r2 = row(2), r3 = row(3);
    Frustum f{{r3 + r0, r3 - r0, r3 + r1, r3 - r1, r3 + r2, r3 - r2}};
    for (glm::vec4& p : f.planes) p /= glm::length(glm::vec3(p));
    return f;
}

bool sphereInFrustum(const Frustum& f, glm::vec3 c, float radius) {
    for (const glm::vec4& p : f.planes)
        if (glm::dot(glm::vec3(p), c) + p.w < -radius) return false;
    return true;
}

const std::array<glm::vec3, kOrderBuckets>& orderBucketDirections() {
    static const std::array<glm::vec3, kOrderBuckets> dirs = [] {
        std::array<glm::vec3, kOrderBuckets> d{};
        int k = 0;
        for (int x = -1; x <= 1; ++x)
            for (int y = -1; y <= 1; ++y)
                for (int z = -1; z <= 1; ++z)
                    if (x || y || z) d[k++] = glm::normalize(glm::vec3(x, y, z));
        return d;
    }();
    return dirs;
}

int orderBucket(glm::vec3 dir) {
    const auto& dirs = orderBucketDirections();
    int best = 0;
    float bestDot = -2;
    for (int i = 0; i < kOrderBuckets; ++i) {
        const float d = glm::dot(dirs[i], dir);
        if (d > bestDot) {
            bestDot = d;
            best = i;
        }
    }
    return best;
}

std::vector<std::uint32_t> backToFrontOrder(const std::vector<glm::vec3>& points, glm::vec3 dir) {
    std::vector<std::uint32_t> order(points.size());
    std::iota(order.begin(), order.end(), 0u);
    std::vector<float> key(points.size());
    for (std::size_t i = 0; i < points.size(); ++i) key[i] = glm::dot(points[i], dir);
    std::stable_sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) { return key[a] > key[b]; });
    return order;
}

} // namespace conifer::render
