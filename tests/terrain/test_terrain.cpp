// The fractal relief (seed §3, §5.1): CPU only.
#include "core/error.hpp"
#include "terrain/fractal_terrain.hpp"

#include <cmath>
#include <glm/geometric.hpp>
#include <gtest/gtest.h>
#include <set>

using namespace conifer;
using terrain::FractalTerrain;
using terrain::TerrainParams;

TEST(TerrainCpu, TrianglesPerMountainAre2PowNPlus1) {
    for (int n : {0, 1, 4, 6, 9, 12}) {
        for (int mountains : {1, 3, 4}) {
            FractalTerrain t({mountains, n, 400.0, 50.0, 5});
            EXPECT_EQ(t.mesh().triangleCount(), static_cast<size_t>(mountains) << (n + 1)) << "n=" << n;
        }
    }
    // The paper's 1024-triangle relief: one mountain at n = 9.
    EXPECT_EQ(FractalTerrain({1, 9, 300.0, 60.0, 3}).mesh().triangleCount(), 1024u);
}

TEST(TerrainCpu, SameSeedSameMeshBitForBit) {
    const FractalTerrain a({4, 8, 400.0, 70.0, 11}), b({4, 8, 400.0, 70.0, 11});
    ASSERT_EQ(a.mesh().positions.size(), b.mesh().positions.size());
    for (size_t i = 0; i < a.mesh().positions.size(); ++i) ASSERT_EQ(a.mesh().positions[i], b.mesh().positions[i]);
    EXPECT_EQ(a.mesh().indices, b.mesh().indices);
    const FractalTerrain c({4, 8, 400.0, 70.0, 12});
    bool differs = false;
    for (size_t i = 0; i < a.mesh().positions.size(); ++i) differs |= a.mesh().positions[i] != c.mesh().positions[i];
    EXPECT_TRUE(differs) << "another seed must give another relief";
}

TEST(TerrainCpu, MeshIsWatertightAcrossMountains) {
    // Every interior edge is shared by exactly two triangles: no cracks between tiles.
    const FractalTerrain t({4, 7, 400.0, 70.0, 2});
    std::map<std::pair<uint32_t, uint32_t>, int> edges;
    const auto& idx = t.mesh().indices;
    for (size_t i = 0; i < idx.size(); i += 3)
        for (int k = 0; k < 3; ++k) edges[std::minmax(idx[i + k], idx[i + (k + 1) % 3])]++;
    int boundary = 0;
    for (const auto& [e, count] : edges) {
        ASSERT_LE(count, 2);
        boundary += count == 1;
    }
    // The outer square only: 4 sides of 2 tiles, each split into 2^(7/2 rounded down) = 8 edges.
    EXPECT_EQ(boundary, 4 * 2 * 8);
}

TEST(TerrainCpu, PerturbationFollowsTheSeedFormula) {
    // epsilon(n) = r * spike * n / count with spike = 0.05 + 0.1 r'.
    EXPECT_DOUBLE_EQ(terrain::seedEpsilon(0.5, 0.0, 3, 6), 0.5 * 0.05 * 3 / 6);
    EXPECT_DOUBLE_EQ(terrain::seedEpsilon(1.0, 1.0, 6, 6), 0.15);
    EXPECT_DOUBLE_EQ(terrain::seedEpsilon(0.7, 0.2, 0, 6), 0.0);
    // Heights are never negative (r in [0, 1)) and bounded.
    const FractalTerrain t({1, 10, 300.0, 60.0, 9});
    EXPECT_GE(t.minHeight(), 0.0f);
    EXPECT_GT(t.maxHeight(), 1.0f);
    EXPECT_LT(t.maxHeight(), 60.0f * 10);
}

TEST(TerrainCpu, HeightQueryInterpolatesTheMesh) {
    const FractalTerrain t({4, 8, 400.0, 70.0, 4});
    // At every vertex the query returns the vertex height.
    for (size_t i = 0; i < t.mesh().positions.size(); i += 37) {
        const glm::vec3 p = t.mesh().positions[i];
        EXPECT_NEAR(t.height(p.x, p.z), p.y, 1e-3f * (1.0f + std::abs(p.y)));
    }
    EXPECT_EQ(t.height(1e4f, 0.0f), 0.0f) << "outside the extent";
    const glm::vec3 n = t.normal(10.0f, -20.0f);
    EXPECT_NEAR(glm::length(n), 1.0f, 1e-5f);
    EXPECT_GT(n.y, 0.0f);
}

TEST(TerrainCpu, NormalsAreUnitAndUpward) {
    const FractalTerrain t({2, 9, 400.0, 70.0, 6});
    for (const glm::vec3& n : t.mesh().normals) {
        ASSERT_NEAR(glm::length(n), 1.0f, 1e-5f);
        ASSERT_GT(n.y, 0.0f);
    }
}

TEST(TerrainCpu, RejectsBadParameters) {
    EXPECT_THROW(terrain::validate({0, 4, 100, 10, 1}, "t"), InputError);
    EXPECT_THROW(terrain::validate({1, 21, 100, 10, 1}, "t"), InputError);
    EXPECT_THROW(terrain::validate({4096, 20, 100, 10, 1}, "t"), InputError) << "triangle budget";
    EXPECT_THROW(terrain::validate({1, 4, NAN, 10, 1}, "t"), InputError);
    EXPECT_THROW(terrain::validate({1, 4, 100, -1, 1}, "t"), InputError);
    try {
        terrain::validate({1, 4, 100, INFINITY, 1}, "scene.json: terrain");
        FAIL();
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("scene.json: terrain.height"), std::string::npos) << e.what();
    }
}
