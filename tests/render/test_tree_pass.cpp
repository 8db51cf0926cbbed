// Level 0 tree passes through a headless GL context: a tree renders, the depth test orders
// trees, the shading is the documented Phong (glsl/lib/phong.glsl), and no GL errors.
#include "gl/shader_library.hpp"
#include "platform/gl_context.hpp"
#include "render/frame_renderer.hpp"
#include "render/tree_pass.hpp"
#include "scene/scene.hpp"
#include "world/world.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <glm/geometric.hpp>
#include <numbers>

using namespace conifer;

namespace {

class TreePassGl : public ::testing::Test {
protected:
    void SetUp() override {
        context_ = platform::createHeadlessContext();
        shaders_ = std::make_unique<gl::ShaderLibrary>(gl::defaultGlslRoot());
    }
    void TearDown() override { EXPECT_TRUE(context_->takeErrors().empty()); }

    image::LinearImage render(const scene::Scene& s, int w, int h) {
        render::FrameRenderer r(*shaders_, s);
        render::RenderTarget target(w, h);
        r.render(render::sceneCamera(s), target);
        const auto errors = context_->takeErrors();
        for (const auto& e : errors) ADD_FAILURE() << "GL: " << e;
        lastStats_ = r.stats();
        return target.read();
    }

    std::unique_ptr<platform::GlContext> context_;
    std::unique_ptr<gl::ShaderLibrary> shaders_;
    render::FrameStats lastStats_;
};

double maxChannelDiff(const float* a, const float* b) {
    double d = 0;
    for (int c = 0; c < 3; ++c) d = std::max(d, std::abs(double(a[c]) - double(b[c])));
    return d;
}

// A flat terrain (height 0) and trees at given x, z, all of one prototype.
std::string flatScene(const std::string& trees, const std::string& camera, const std::string& extra = "") {
    return R"({ "seed": 4, "camera": )" + camera + R"(,
      "terrain": { "mountains": 1, "subdivisions": 2, "extent": 80, "height": 0 },
      "lights": { "suns": [ { "direction": [0, 0, 1], "color": [1, 1, 1], "intensity": 2 } ],
                  "sky": { "color": [1, 1, 1], "intensity": 0.3 } },
      "prototypes": [ { "name": "p", "grammar": "simple_pine.lsys", "defines": { "CONES": 32 },
          "needles": { "per_cone": 16, "length": 0.3, "radius": 0.003 },
          "bark_material": { "diffuse": [0.3, 0.2, 0.1], "specular": [0.1, 0.1, 0.1], "shininess": 10 } } ],
      "forest": { "trees": [ )" + trees + R"( ] } )" + extra + "}";
}

} // namespace

TEST(TreeMeshCpu, UnitCylinderIsClosedAndRound) {
    const render::CylinderMesh m = render::unitCylinder(8);
    EXPECT_EQ(m.triangleCount(), 2u * 8 + 2u * 6);
    // Every vertex lies on the circle of radius pi / (8 sin(pi / 8)), side vertices with their
    // radial normal; caps point along ±Y.
    const double circumradius = M_PI / (8 * std::sin(M_PI / 8));
    for (std::size_t v = 0; v < m.vertices.size() / 6; ++v) {
        const float* p = &m.vertices[v * 6];
        EXPECT_NEAR(std::hypot(p[0], p[2]), circumradius, 1e-6);
        EXPECT_NEAR(std::hypot(std::hypot(p[3], p[4]), p[5]), 1.0, 1e-6);
        if (p[4] == 0) {
            EXPECT_NEAR(p[3], p[0] / circumradius, 1e-6);
            EXPECT_NEAR(p[5], p[2] / circumradius, 1e-6);
        }
    }
    // Its projected width averaged over the roll is the unit cylinder's, 2 (brute force over
    // 3600 rolls), and stays within -5.2 .. +2.6 % of it.
    double sum = 0, lo = 1e9, hi = 0;
    for (int k = 0; k < 3600; ++k) {
        const double a = 2 * M_PI * k / 3600, dx = std::cos(a), dz = std::sin(a);
        double mn = 1e9, mx = -1e9;
        for (std::size_t v = 0; v < m.vertices.size() / 6; ++v) {
            const double t = m.vertices[v * 6] * dx + m.vertices[v * 6 + 2] * dz;
            mn = std::min(mn, t);
            mx = std::max(mx, t);
        }
        sum += mx - mn;
        lo = std::min(lo, mx - mn);
        hi = std::max(hi, mx - mn);
    }
    EXPECT_NEAR(sum / 3600, 2.0, 1e-4);
    EXPECT_GT(lo, 2 * 0.947);
    EXPECT_LT(hi, 2 * 1.027);
    // Closed surface: every undirected edge is shared by exactly two triangles.
    std::map<std::pair<std::uint32_t, std::uint32_t>, int> edges;
    auto key = [&](std::uint32_t a) { // weld vertices at equal positions
        for (std::uint32_t b = 0; b < a; ++b)
            if (std::equal(&m.vertices[a * 6], &m.vertices[a * 6] + 3, &m.vertices[b * 6])) return b;
        return a;
    };
    for (std::size_t t = 0; t < m.indices.size(); t += 3)
        for (int e = 0; e < 3; ++e) {
            std::uint32_t a = key(m.indices[t + e]), b = key(m.indices[t + (e + 1) % 3]);
            edges[{std::min(a, b), std::max(a, b)}]++;
        }
    for (const auto& [edge, n] : edges) EXPECT_EQ(n, 2) << edge.first << "-" << edge.second;
}

TEST(TreeMeshCpu, UploadedNeedlesAreTheTwigNeedles) {
    const scene::Scene s = scene::loadScene(std::string(CONIFER_TEST_SCENES) + "/paper_5_1_one_16_8_20.json");
    const world::World w = world::buildWorld(s);
    const auto needles = render::explicitNeedles(w.prototypes[0].model);
    ASSERT_EQ(needles.size(), 2560u);
    for (const auto& n : needles) {
        EXPECT_NEAR(glm::length(glm::vec3(n.directionRadius)), 1.0, 1e-6);
        EXPECT_FLOAT_EQ(n.baseLength.w, 0.12f);
        EXPECT_FLOAT_EQ(n.directionRadius.w, 0.0012f);
    }
}

TEST_F(TreePassGl, TreeRendersAndCountsItsDraws) {
    scene::Scene s = scene::loadScene(std::string(CONIFER_TEST_SCENES) + "/single_simple_pine.json");
    const image::LinearImage withTree = render(s, 160, 120);
    EXPECT_EQ(lastStats_.trees, 1u);
    EXPECT_EQ(lastStats_.needlesDrawn, 16u * 2 * 40 * 16); // BRANCHES 16 (x2 mirrors), CONES 40, N 16
    EXPECT_EQ(lastStats_.treeDrawCalls, 2u);
    EXPECT_EQ(lastStats_.instanceBytes, 32u);
    s.forest.trees.clear();
    const image::LinearImage bare = render(s, 160, 120);
    EXPECT_EQ(lastStats_.trees, 0u);
    EXPECT_EQ(lastStats_.treeDrawCalls, 0u);
    int changed = 0;
    for (int y = 0; y < 120; ++y)
        for (int x = 0; x < 160; ++x) changed += maxChannelDiff(withTree.pixel(x, y), bare.pixel(x, y)) > 1e-3;
    RecordProperty("tree_pixels", changed);
    EXPECT_GT(changed, 400) << "the tree covers a good part of the frame";
    EXPECT_LT(changed, 160 * 120 / 2);
}

// The near tree is drawn first; where it covers a pixel, the far tree behind it (drawn later)
// must not show: the image there is the near-tree-only image, bit for bit.
TEST_F(TreePassGl, DepthHidesTheFarTreeBehindTheNearOne) {
    const std::string camera = R"({ "eye": [0, 6, 26], "target": [0, 6, 0], "fov": 40 })";
    const std::string nearTree = R"({ "prototype": "p", "position": [0, 0] })";
    const std::string farTree = R"({ "prototype": "p", "position": [1.5, -12], "rotation": 70 })";
    const auto empty = render(scene::parseScene(flatScene("", camera), "empty.json", "."), 160, 120);
    const auto nearOnly = render(scene::parseScene(flatScene(nearTree, camera), "near.json", "."), 160, 120);
    const auto both = render(scene::parseScene(flatScene(nearTree + "," + farTree, camera), "both.json", "."), 160, 120);
    int covered = 0, coveredChanged = 0, farVisible = 0;
    for (int y = 0; y < 120; ++y)
        for (int x = 0; x < 160; ++x) {
            const bool nearCovers = maxChannelDiff(nearOnly.pixel(x, y), empty.pixel(x, y)) > 1e-4;
            const double d = maxChannelDiff(both.pixel(x, y), nearOnly.pixel(x, y));
            if (nearCovers) {
                ++covered;
                coveredChanged += d > 1e-6;
            } else {
                farVisible += d > 1e-4;
            }
        }
    RecordProperty("near_tree_pixels", covered);
    RecordProperty("far_tree_pixels_visible", farVisible);
    EXPECT_GT(covered, 200);
    EXPECT_GT(farVisible, 50) << "the far tree must show beside the near one, else the test proves nothing";
    EXPECT_EQ(coveredChanged, 0);
}

// The trunk seen head-on, sun and eye both along +Z: the centre pixel must be
// E (kd/π N·L + ks (N·H)^n) + kd skyAmbient (1 + N.y)/2, with N the frustum normal of the
// first trunk segment (tilted up by its taper) — glsl/lib/phong.glsl, evaluated here in double.
TEST_F(TreePassGl, TrunkRadianceIsPhong) {
    const std::string camera = R"({ "eye": [0, 1.5, 4], "target": [0, 1.5, 0], "fov": 10 })";
    const scene::Scene s = scene::parseScene(flatScene(R"({ "prototype": "p", "position": [0, 0] })", camera),
                                             "trunk.json", ".");
    const world::World w = world::buildWorld(s);
    const forest::BranchSegment& seg = w.prototypes[0].model.segments.at(0);
    ASSERT_GT(seg.lengthWorld, 1.5);
    const double tilt = (seg.radiusBaseWorld - seg.radiusTopWorld) / seg.lengthWorld;
    const glm::dvec3 N = glm::normalize(glm::dvec3(0, tilt, 1));
    const glm::dvec3 L(0, 0, 1);
    const double rHit = seg.radiusBaseWorld + (seg.radiusTopWorld - seg.radiusBaseWorld) * 1.5 / seg.lengthWorld;
    const glm::dvec3 V = glm::normalize(glm::dvec3(0, 0, 4 - rHit));
    const glm::dvec3 H = glm::normalize(L + V);
    const double E = 2, sky = 0.3, ks = 0.1, n = 10;
    const double kd[3] = {0.3, 0.2, 0.1};
    const auto img = render(s, 161, 121);
    const float* px = img.pixel(80, 60);
    for (int c = 0; c < 3; ++c) {
        const double expected = E * (kd[c] / std::numbers::pi * glm::dot(N, L) + ks * std::pow(glm::dot(N, H), n)) +
                                kd[c] * sky * (0.5 + 0.5 * N.y);
        EXPECT_NEAR(px[c], expected, 2e-3 * expected) << "channel " << c;
        RecordProperty("rel_error_" + std::to_string(c), std::to_string(px[c] / expected - 1));
    }
}
