#include "terrain/fractal_terrain.hpp"

#include "core/error.hpp"
#include "core/rng.hpp"

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <map>
#include <string>

namespace conifer::terrain {

double seedEpsilon(double r, double rPrime, int n, int count) {
    const double spike = 0.05 + 0.1 * rPrime;
    return r * spike * n / count;
}

void validate(const TerrainParams& p, const std::string& keyPrefix) {
    auto fail = [&](const std::string& key, const std::string& why) {
        throw InputError(keyPrefix + "." + key, why);
    };
    if (p.mountains < 1 || p.mountains > 4096) fail("mountains", "must be in 1..4096, got " + std::to_string(p.mountains));
    if (p.subdivisions < 0 || p.subdivisions > 20)
        fail("subdivisions", "must be in 0..20 (2^(n+1) triangles per mountain), got " + std::to_string(p.subdivisions));
    const double triangles = p.mountains * std::ldexp(1.0, p.subdivisions + 1);
    if (triangles > 8e6) fail("subdivisions", "terrain would have " + std::to_string(static_cast<long long>(triangles)) + " triangles, over the limit of 8000000");
    if (!std::isfinite(p.extentWorld) || p.extentWorld <= 0 || p.extentWorld > 1e6)
        fail("extent", "must be finite, in (0, 1e6] metres");
    if (!std::isfinite(p.heightWorld) || p.heightWorld < 0 || p.heightWorld > 1e5)
        fail("height", "must be finite, in [0, 1e5] metres");
}

namespace {

struct Bisector {
    std::vector<glm::vec3>& positions;
    std::vector<std::uint32_t>& indices;
    // Midpoints are shared between neighbouring triangles and tiles, so the relief is one
    // crack-free mesh; an ordered map keeps the construction deterministic.
    std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> midpoints;
    Rng* rng = nullptr; // the mountain being subdivided
    int count = 0;
    double heightWorld = 0;
    float tileWorld = 1;
    float halfExtent = 1;

    bool onOuterBoundary(const glm::vec3& p) const {
        const float eps = 1e-4f * tileWorld;
        return std::abs(std::abs(p.x) - halfExtent) < eps || std::abs(std::abs(p.z) - halfExtent) < eps;
    }

    std::uint32_t midpoint(std::uint32_t a, std::uint32_t b, int depth) {
        const auto key = std::minmax(a, b);
        if (auto it = midpoints.find(key); it != midpoints.end()) return it->second;
        glm::vec3 m = 0.5f * (positions[a] + positions[b]);
        const double r = rng->uniform(), rPrime = rng->uniform();
        if (!onOuterBoundary(m)) {
            // seed §3: epsilon(n) with n the levels still to come, so coarse vertices move
            // most; scaled by the edge length so the relief keeps its shape at any level.
            const double edge = glm::length(positions[a] - positions[b]) / tileWorld;
            m.y += static_cast<float>(heightWorld * seedEpsilon(r, rPrime, count - depth, count) *
                                      (4.0 * edge + 1.0));
        }
        positions.push_back(m);
        const auto index = static_cast<std::uint32_t>(positions.size() - 1);
        midpoints.emplace(key, index);
        return index;
    }

    // Triangle (apex, left, right) with hypotenuse left-right, counter-clockwise seen from +Y.
    void bisect(std::uint32_t apex, std::uint32_t left, std::uint32_t right, int depth) {
        if (depth == count) {
            indices.insert(indices.end(), {apex, left, right});
            return;
        }
        const std::uint32_t m = midpoint(left, right, depth);
        bisect(m, apex, left, depth + 1);
        bisect(m, right, apex, depth + 1);
    }
};

} // namespace

FractalTerrain::FractalTerrain(const TerrainParams& params) : params_(params) {
    validate(params, "terrain");
    const int columns = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(params.mountains))));
    const int rows = (params.mountains + columns - 1) / columns;
    const float tile = static_cast<float>(params.extentWorld) / static_cast<float>(std::max(columns, rows));
    const float half = 0.5f * static_cast<float>(params.extentWorld);
    // Tile corners, shared between neighbouring mountains.
    auto corner = [&](int cx, int cz) {
        return static_cast<std::uint32_t>(cz * (columns + 1) + cx);
    };
    for (int cz = 0; cz <= rows; ++cz)
        for (int cx = 0; cx <= columns; ++cx)
            mesh_.positions.push_back({-half + tile * static_cast<float>(cx), 0.0f, -half + tile * static_cast<float>(cz)});
    Bisector b{mesh_.positions, mesh_.indices, {}, nullptr, params.subdivisions, params.heightWorld, tile, half};
    // Mountains fill the grid row by row; when there are fewer than rows * columns, the
    // last row is partly empty (height 0 there).
    for (int m = 0; m < params.mountains; ++m) {
        Rng rng(mixSeed(params.seed, static_cast<std::uint64_t>(m)));
        b.rng = &rng;
        const int cx = m % columns, cz = m / columns;
        const std::uint32_t c00 = corner(cx, cz), c10 = corner(cx + 1, cz), c11 = corner(cx + 1, cz + 1),
                            c01 = corner(cx, cz + 1);
        // Two right triangles sharing the diagonal as hypotenuse, each bisected n times:
        // 2 * 2^n = 2^(n+1) triangles per mountain.
        b.bisect(c00, c01, c10, 0);
        b.bisect(c11, c10, c01, 0);
    }
    b.rng = nullptr;

    // Per-vertex normals, area-weighted over the shared mesh.
    mesh_.normals.assign(mesh_.positions.size(), glm::vec3(0));
    for (size_t t = 0; t + 2 < mesh_.indices.size(); t += 3) {
        const auto i0 = mesh_.indices[t], i1 = mesh_.indices[t + 1], i2 = mesh_.indices[t + 2];
        const glm::vec3 n = glm::cross(mesh_.positions[i1] - mesh_.positions[i0],
                                       mesh_.positions[i2] - mesh_.positions[i0]);
        mesh_.normals[i0] += n;
        mesh_.normals[i1] += n;
        mesh_.normals[i2] += n;
    }
    for (auto& n : mesh_.normals) n = glm::length(n) > 0 ? glm::normalize(n) : glm::vec3(0, 1, 0);

    minHeight_ = maxHeight_ = 0;
    for (const auto& p : mesh_.positions) {
        minHeight_ = std::min(minHeight_, p.y);
        maxHeight_ = std::max(maxHeight_, p.y);
    }

    // Acceleration grid for height queries.
    gridSize_ = std::clamp(static_cast<int>(std::sqrt(static_cast<double>(mesh_.triangleCount()) / 2.0)), 1, 1024);
    grid_.assign(static_cast<size_t>(gridSize_) * gridSize_, {});
    const float cell = static_cast<float>(params.extentWorld) / static_cast<float>(gridSize_);
    auto cellOf = [&](float v) {
        return std::clamp(static_cast<int>(std::floor((v + half) / cell)), 0, gridSize_ - 1);
    };
    for (size_t t = 0; t + 2 < mesh_.indices.size(); t += 3) {
        float xmin = 1e30f, xmax = -1e30f, zmin = 1e30f, zmax = -1e30f;
        for (int k = 0; k < 3; ++k) {
            const glm::vec3& p = mesh_.positions[mesh_.indices[t + k]];
            xmin = std::min(xmin, p.x); xmax = std::max(xmax, p.x);
            zmin = std::min(zmin, p.z); zmax = std::max(zmax, p.z);
        }
        for (int gz = cellOf(zmin); gz <= cellOf(zmax); ++gz)
            for (int gx = cellOf(xmin); gx <= cellOf(xmax); ++gx)
                grid_[static_cast<size_t>(gz) * gridSize_ + gx].push_back(static_cast<std::uint32_t>(t / 3));
    }
}

long FractalTerrain::triangleAt(float x, float z, glm::vec3& bary) const {
    const float half = 0.5f * static_cast<float>(params_.extentWorld);
    if (!(x >= -half && x <= half && z >= -half && z <= half)) return -1;
    const float cell = static_cast<float>(params_.extentWorld) / static_cast<float>(gridSize_);
    const int gx = std::clamp(static_cast<int>((x + half) / cell), 0, gridSize_ - 1);
    const int gz = std::clamp(static_cast<int>((z + half) / cell), 0, gridSize_ - 1);
    for (std::uint32_t t : grid_[static_cast<size_t>(gz) * gridSize_ + gx]) {
        const glm::vec3& a = mesh_.positions[mesh_.indices[3 * t]];
        const glm::vec3& b = mesh_.positions[mesh_.indices[3 * t + 1]];
        const glm::vec3& c = mesh_.positions[mesh_.indices[3 * t + 2]];
        const float det = (b.z - c.z) * (a.x - c.x) + (c.x - b.x) * (a.z - c.z);
        if (std::abs(det) < 1e-12f) continue;
        const float l0 = ((b.z - c.z) * (x - c.x) + (c.x - b.x) * (z - c.z)) / det;
        const float l1 = ((c.z - a.z) * (x - c.x) + (a.x - c.x) * (z - c.z)) / det;
        const float l2 = 1.0f - l0 - l1;
        const float eps = -1e-5f;
        if (l0 >= eps && l1 >= eps && l2 >= eps) {
            bary = {l0, l1, l2};
            return t;
        }
    }
    return -1;
}

float FractalTerrain::height(float x, float z) const {
    glm::vec3 bary;
    const long t = triangleAt(x, z, bary);
    if (t < 0) return 0.0f;
    const auto* idx = &mesh_.indices[3 * static_cast<size_t>(t)];
    return bary.x * mesh_.positions[idx[0]].y + bary.y * mesh_.positions[idx[1]].y +
           bary.z * mesh_.positions[idx[2]].y;
}

glm::vec3 FractalTerrain::normal(float x, float z) const {
    glm::vec3 bary;
    const long t = triangleAt(x, z, bary);
    if (t < 0) return {0, 1, 0};
    const auto* idx = &mesh_.indices[3 * static_cast<size_t>(t)];
    const glm::vec3 n = glm::cross(mesh_.positions[idx[1]] - mesh_.positions[idx[0]],
                                   mesh_.positions[idx[2]] - mesh_.positions[idx[0]]);
    return glm::normalize(n.y < 0 ? -n : n);
}

} // namespace conifer::terrain
