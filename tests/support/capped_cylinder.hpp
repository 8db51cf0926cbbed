#pragma once
// Ray against a capped cylinder (an explicit needle) for the brute-force references of the
// tests: the one intersection routine behind the cone and twig ray casters.
#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <glm/vec3.hpp>
#include <limits>

namespace conifer::testing {

struct CylinderInterval {
    double enter = 0, exit = 0; // parameters along o + t d
    bool enterThroughCap = false;
    glm::dvec3 normalAtEnter{0}; // outward, unit
};

// The interval [t0, t1] of o + t·d inside the infinite cylinder of radius r whose axis passes
// through the origin, given the ray's components perpendicular to the axis: origin wPerp,
// direction dPerp. A ray parallel to the axis is inside for every t, or never.
inline bool infiniteCylinderInterval(const glm::dvec3& wPerp, const glm::dvec3& dPerp, double r,
                                     double& t0, double& t1) {
    constexpr double inf = std::numeric_limits<double>::infinity();
    const double a2 = glm::dot(dPerp, dPerp), b = glm::dot(wPerp, dPerp);
    const double c = glm::dot(wPerp, wPerp) - r * r;
    t0 = -inf;
    t1 = inf;
    if (a2 < 1e-24) return c <= 0;
    const double disc = b * b - a2 * c;
    if (disc < 0) return false;
    const double sq = std::sqrt(disc);
    t0 = (-b - sq) / a2;
    t1 = (-b + sq) / a2;
    return true;
}

// The interval of o + t·d inside the cylinder of radius r around base + s·axis, s in [0, l]
// (axis unit), end caps included. Returns false when the ray misses it.
inline bool cappedCylinderInterval(const glm::dvec3& base, const glm::dvec3& axis, double r, double l,
                                   const glm::dvec3& o, const glm::dvec3& d, CylinderInterval& out) {
    constexpr double inf = std::numeric_limits<double>::infinity();
    const glm::dvec3 w = o - base;
    const double ha = glm::dot(w, axis), da = glm::dot(d, axis);
    const glm::dvec3 wPerp = w - ha * axis, dPerp = d - da * axis;
    // Infinite cylinder first: it rejects almost every needle with a dozen flops.
    double tc0, tc1;
    if (!infiniteCylinderInterval(wPerp, dPerp, r, tc0, tc1)) return false;
    double ts0 = -inf, ts1 = inf;
    if (std::abs(da) < 1e-15) {
        if (ha < 0 || ha > l) return false;
    } else {
        ts0 = -ha / da;
        ts1 = (l - ha) / da;
        if (ts0 > ts1) std::swap(ts0, ts1);
    }
    out.enter = std::max(ts0, tc0);
    out.exit = std::min(ts1, tc1);
    if (out.enter > out.exit) return false;
    out.enterThroughCap = ts0 > tc0;
    out.normalAtEnter = out.enterThroughCap ? (da > 0 ? -axis : axis)
                                            : glm::normalize(wPerp + out.enter * dPerp);
    return true;
}

} // namespace conifer::testing
