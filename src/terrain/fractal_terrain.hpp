#pragma once
// Fractal relief by recursive subdivision with perturbed new vertices (seed §3, §5.1).
// Each mountain is a square tile; subdivision is longest-edge bisection, so a mountain of
// level n has exactly 2^(n+1) triangles (the seed's formula; see README on its examples).
// World space: metres, Y up, the terrain covers x,z in [-extent/2, extent/2].
#include <cstdint>
#include <string>
#include <glm/vec3.hpp>
#include <vector>

namespace conifer::terrain {

struct TerrainParams {
    int mountains = 1;          // tiles, laid out on a near-square grid
    int subdivisions = 9;       // bisection levels n per mountain: 2^(n+1) triangles
    double extentWorld = 400.0; // side of the square the terrain covers
    double heightWorld = 60.0;  // vertical scale of the perturbation
    std::uint64_t seed = 1;
};

struct TerrainMesh {
    std::vector<glm::vec3> positions;
    std::vector<glm::vec3> normals; // per vertex, area-weighted, unit
    std::vector<std::uint32_t> indices;
    std::size_t triangleCount() const { return indices.size() / 3; }
};

// The seed's perturbation, with r, r' from a seeded portable RNG instead of rand():
// epsilon(n) = r * spike * n / count, spike = 0.05 + 0.1 r'  (count = the level wanted).
double seedEpsilon(double r, double rPrime, int n, int count);

class FractalTerrain {
public:
    explicit FractalTerrain(const TerrainParams& params);

    const TerrainParams& params() const { return params_; }
    const TerrainMesh& mesh() const { return mesh_; }
    // Height of the surface at (x, z), and its unit geometric normal; outside: height 0, +Y.
    float height(float x, float z) const;
    glm::vec3 normal(float x, float z) const;
    float minHeight() const { return minHeight_; }
    float maxHeight() const { return maxHeight_; }

private:
    // Index of the triangle under (x, z), or -1.
    long triangleAt(float x, float z, glm::vec3& barycentric) const;

    TerrainParams params_;
    TerrainMesh mesh_;
    // A uniform grid over the extent: each cell lists the triangles overlapping it.
    int gridSize_ = 1;
    std::vector<std::vector<std::uint32_t>> grid_;
    float minHeight_ = 0, maxHeight_ = 0;
};

// Validates params; throws InputError with `keyPrefix` (e.g. "scene.json: terrain").
void validate(const TerrainParams& params, const std::string& keyPrefix);

} // namespace conifer::terrain
