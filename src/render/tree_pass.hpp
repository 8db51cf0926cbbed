#pragma once
// Level 0 of the hierarchy (seed §4.2, the explicit ground truth): the trunk and branches as
// tapered capped cylinders and every needle as a real capped cylinder, shaded per pixel with
// Phong (glsl/lib/phong.glsl). Built once per World:
//   - two unit cylinder meshes (wood: kWoodSides sides, needles: kNeedleSides sides);
//   - per prototype, one SSBO of its branch segments and one of its needles (tree space);
//   - one SSBO of all tree instances (32 bytes each), sorted by prototype.
// A frame issues two instanced draws per prototype (wood, needles), instance i being item
// i % itemsPerTree of tree firstTree + i / itemsPerTree; nothing is rebuilt or allocated per
// frame.
#include <cstdint>
#include <vector>

#include <glm/vec4.hpp>

#include "gl/objects.hpp"
#include "gl/shader_library.hpp"
#include "render/pass_variant.hpp"
#include "world/world.hpp"

namespace conifer::render {

constexpr int kNeedleSides = 8;
constexpr int kWoodSides = 12;
constexpr unsigned kTreeInstanceBinding = 1; // glsl/tree/tree_instances.glsl
constexpr unsigned kTreeItemBinding = 2;     // segments or needles of one prototype

// One tree as the GPU reads it (std430), glsl/tree/tree_instances.glsl.
struct TreeInstanceGpu {
    glm::vec4 positionScale; // xyz foot of the trunk (world), w uniform scale
    glm::vec4 tintRotation;  // rgb diffuse tint, a rotation about +Y (radians)
};
static_assert(sizeof(TreeInstanceGpu) == 32, "TreeInstanceGpu must match glsl/tree/tree_instances.glsl");

// One needle (tree space), glsl/tree/needle_explicit.vert.
struct NeedleGpu {
    glm::vec4 baseLength;      // xyz base, w length
    glm::vec4 directionRadius; // xyz unit direction, w radius
};
static_assert(sizeof(NeedleGpu) == 32, "NeedleGpu must match glsl/tree/needle_explicit.vert");

// One branch segment (tree space), glsl/tree/branch.vert.
struct SegmentGpu {
    glm::vec4 baseLength;     // xyz base, w length
    glm::vec4 axisRadiusBase; // xyz unit axis, w radius at the base
    glm::vec4 radiusTop;      // x radius at the top
};
static_assert(sizeof(SegmentGpu) == 48, "SegmentGpu must match glsl/tree/branch.vert");

// A unit cylinder along +Y (radius 1, y in [0, 1]) with both caps as an n-sided prism whose
// mean projected width is the cylinder's (corners at radius pi / (n sin(pi / n))): positions
// and normals interleaved (6 floats per vertex), triangle indices. Side normals are radial
// (unit); caps flat.
struct CylinderMesh {
    std::vector<float> vertices;
    std::vector<std::uint32_t> indices;
    std::size_t triangleCount() const { return indices.size() / 3; }
};
CylinderMesh unitCylinder(int sides);

// The GPU records of one prototype, as uploaded.
std::vector<NeedleGpu> explicitNeedles(const forest::TreeModel& tree);
std::vector<SegmentGpu> branchSegments(const forest::TreeModel& tree);

struct TreePassStats {
    std::int64_t drawCalls = 0;         // per frame
    std::int64_t needlesDrawn = 0;      // per frame
    std::int64_t segmentsDrawn = 0;     // per frame
    std::int64_t trianglesDrawn = 0;    // per frame
    std::int64_t geometryBytes = 0;     // prototype buffers + unit meshes
    std::int64_t instanceBytes = 0;     // tree instance buffer
};

class TreePass {
public:
    TreePass(const gl::ShaderLibrary& shaders, const world::World& world, const PassVariant& variant = {});
    void draw() const; // frame uniforms bound by the caller; depth test on
    const TreePassStats& stats() const { return stats_; }

private:
    struct Mesh {
        gl::VertexArray vao;
        gl::Buffer vertices, indices;
        GLsizei indexCount = 0;
    };
    struct PrototypeGpu {
        gl::Buffer segments, needles;
        GLint segmentCount = 0, needleCount = 0;
        GLint firstTree = 0, treeCount = 0;
        scene::Material needle, bark;
        glm::vec3 barkUpperDiffuse{0.0f}; // the bark's colour by height (world::Prototype)
        glm::vec2 barkBandTree{0.0f};
    };
    static Mesh uploadMesh(const CylinderMesh& mesh, std::int64_t& bytes);
    void drawItems(const gl::Program& program, const Mesh& mesh, const gl::Buffer& items,
                   GLint itemCount, const PrototypeGpu& p, const scene::Material& m, std::size_t index) const;

    gl::Program needleProgram_, branchProgram_;
    Mesh needleMesh_, woodMesh_;
    gl::Buffer instances_;
    std::vector<PrototypeGpu> prototypes_;
    TreePassStats stats_;
};

} // namespace conifer::render
