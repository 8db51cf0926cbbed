#include "render/tree_pass.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "forest/twig.hpp"

namespace conifer::render {

CylinderMesh unitCylinder(int sides) {
    CylinderMesh m;
    auto vertex = [&](float x, float y, float z, float nx, float ny, float nz) {
        m.vertices.insert(m.vertices.end(), {x, y, z, nx, ny, nz});
        return static_cast<std::uint32_t>(m.vertices.size() / 6 - 1);
    };
    // The prism's corners at circumradius pi / (n sin(pi / n)) (1.0262 for 8 sides): its
    // projected width averaged over the roll (perimeter / pi, Cauchy) is then the unit
    // cylinder's, 2, so explicit needles cover what true cylinders cover on average (at
    // circumradius 1 an octagon is 2.6 % thinner; per view now -5.2 .. +2.6 %).
    const double circumradius = std::numbers::pi / (sides * std::sin(std::numbers::pi / sides));
    std::vector<float> c(sides), s(sides), x(sides), z(sides); // unit direction, corner
    for (int i = 0; i < sides; ++i) {
        const double a = 2.0 * std::numbers::pi * i / sides;
        c[i] = static_cast<float>(std::cos(a));
        s[i] = static_cast<float>(std::sin(a));
        x[i] = static_cast<float>(circumradius * std::cos(a));
        z[i] = static_cast<float>(circumradius * std::sin(a));
    }
    // Side: two rings sharing radial normals, so the cylinder shades round between facets.
    const std::uint32_t side = static_cast<std::uint32_t>(m.vertices.size() / 6);
    for (int i = 0; i < sides; ++i) {
        vertex(x[i], 0, z[i], c[i], 0, s[i]);
        vertex(x[i], 1, z[i], c[i], 0, s[i]);
    }
    for (int i = 0; i < sides; ++i) {
        const std::uint32_t b0 = side + 2 * i, t0 = b0 + 1;
        const std::uint32_t b1 = side + 2 * ((i + 1) % sides), t1 = b1 + 1;
        m.indices.insert(m.indices.end(), {b0, t0, t1, b0, t1, b1});
    }
    // Caps: flat fans.
    for (float y : {0.0f, 1.0f}) {
        const std::uint32_t first = static_cast<std::uint32_t>(m.vertices.size() / 6);
        for (int i = 0; i < sides; ++i) vertex(x[i], y, z[i], 0, y > 0 ? 1.0f : -1.0f, 0);
        for (int i = 1; i + 1 < sides; ++i)
            m.indices.insert(m.indices.end(), {first, first + i, first + i + 1});
    }
    return m;
}

std::vector<NeedleGpu> explicitNeedles(const forest::TreeModel& tree) {
    std::vector<NeedleGpu> out;
    for (const forest::TwigPlacement& twig : tree.twigs) {
        for (const forest::Needle& n : forest::twigNeedles(tree.cone, twig)) {
            out.push_back({glm::vec4(glm::vec3(n.base), static_cast<float>(n.lengthWorld)),
                           glm::vec4(glm::vec3(n.direction), static_cast<float>(n.radiusWorld))});
        }
    }
    return out;
}

std::vector<SegmentGpu> branchSegments(const forest::TreeModel& tree) {
    std::vector<SegmentGpu> out;
    out.reserve(tree.segments.size());
    for (const forest::BranchSegment& s : tree.segments) {
        if (!(s.lengthWorld > 0)) continue;
        out.push_back({glm::vec4(glm::vec3(s.base), static_cast<float>(s.lengthWorld)),
                       glm::vec4(glm::vec3(s.axis), static_cast<float>(s.radiusBaseWorld)),
                       glm::vec4(static_cast<float>(s.radiusTopWorld), 0, 0, 0)});
    }
    return out;
}

TreePass::Mesh TreePass::uploadMesh(const CylinderMesh& mesh, std::int64_t& bytes) {
    Mesh m{gl::VertexArray::create(), gl::Buffer::create(), gl::Buffer::create(),
           static_cast<GLsizei>(mesh.indices.size())};
    const auto vb = static_cast<GLsizeiptr>(mesh.vertices.size() * sizeof(float));
    const auto ib = static_cast<GLsizeiptr>(mesh.indices.size() * sizeof(std::uint32_t));
    glNamedBufferStorage(m.vertices.id(), vb, mesh.vertices.data(), 0);
    glNamedBufferStorage(m.indices.id(), ib, mesh.indices.data(), 0);
    bytes += vb + ib;
    glVertexArrayVertexBuffer(m.vao.id(), 0, m.vertices.id(), 0, 6 * sizeof(float));
    glVertexArrayElementBuffer(m.vao.id(), m.indices.id());
    for (GLuint a = 0; a < 2; ++a) {
        glEnableVertexArrayAttrib(m.vao.id(), a);
        glVertexArrayAttribFormat(m.vao.id(), a, 3, GL_FLOAT, GL_FALSE, a * 3 * sizeof(float));
        glVertexArrayAttribBinding(m.vao.id(), a, 0);
    }
    return m;
}

TreePass::TreePass(const gl::ShaderLibrary& shaders, const world::World& world, const PassVariant& variant)
    : needleProgram_(shaders.program({"tree/needle_explicit.vert", "tree/phong_surface.frag"}, variant.defines())),
      branchProgram_(shaders.program({"tree/branch.vert", "tree/phong_surface.frag"}, variant.defines({{"TREE_BARK", "1"}}))) {
    needleMesh_ = uploadMesh(unitCylinder(kNeedleSides), stats_.geometryBytes);
    woodMesh_ = uploadMesh(unitCylinder(kWoodSides), stats_.geometryBytes);

    // Instances sorted by prototype, so that each prototype's trees are one range.
    std::vector<TreeInstanceGpu> gpu;
    gpu.reserve(world.instances.size());
    for (std::size_t p = 0; p < world.prototypes.size(); ++p) {
        PrototypeGpu proto;
        proto.firstTree = static_cast<GLint>(gpu.size());
        for (const forest::TreeInstance& t : world.instances) {
            if (t.prototype != p) continue;
            gpu.push_back({glm::vec4(t.position, t.scale), glm::vec4(t.tint, t.rotationY)});
        }
        proto.treeCount = static_cast<GLint>(gpu.size()) - proto.firstTree;
        const world::Prototype& src = world.prototypes[p];
        const std::vector<SegmentGpu> segments = branchSegments(src.model);
        const std::vector<NeedleGpu> needles = explicitNeedles(src.model);
        proto.segments = gl::staticBuffer(segments, stats_.geometryBytes);
        proto.needles = gl::staticBuffer(needles, stats_.geometryBytes);
        proto.segmentCount = static_cast<GLint>(segments.size());
        proto.needleCount = static_cast<GLint>(needles.size());
        proto.needle = src.needle;
        proto.bark = src.bark;
        proto.barkUpperDiffuse = src.barkUpperDiffuse;
        proto.barkBandTree = src.barkBandTree;

        const std::int64_t trees = proto.treeCount;
        if (trees > 0) {
            stats_.drawCalls += (proto.segmentCount > 0) + (proto.needleCount > 0);
            stats_.needlesDrawn += trees * proto.needleCount;
            stats_.segmentsDrawn += trees * proto.segmentCount;
            stats_.trianglesDrawn += trees * (proto.needleCount * static_cast<std::int64_t>(needleMesh_.indexCount / 3) +
                                              proto.segmentCount * static_cast<std::int64_t>(woodMesh_.indexCount / 3));
        }
        prototypes_.push_back(std::move(proto));
    }
    instances_ = gl::staticBuffer(gpu, stats_.instanceBytes);
}

void TreePass::drawItems(const gl::Program& program, const Mesh& mesh, const gl::Buffer& items,
                         GLint itemCount, const PrototypeGpu& p, const scene::Material& m, std::size_t index) const {
    if (itemCount <= 0 || p.treeCount <= 0) return;
    const GLuint id = program.id();
    glUseProgram(id);
    glProgramUniform3fv(id, glGetUniformLocation(id, "uDiffuse"), 1, &m.diffuse.x);
    glProgramUniform3fv(id, glGetUniformLocation(id, "uSpecular"), 1, &m.specular.x);
    glProgramUniform1f(id, glGetUniformLocation(id, "uShininess"), m.shininess);
    // The wood program's bark by height (a location of -1, the needles', is not sent).
    if (const GLint up = glGetUniformLocation(id, "uBarkUpperDiffuse"); up >= 0) {
        glProgramUniform3fv(id, up, 1, &p.barkUpperDiffuse.x);
        glProgramUniform2fv(id, glGetUniformLocation(id, "uBarkBand"), 1, &p.barkBandTree.x);
    }
    glProgramUniform1i(id, glGetUniformLocation(id, "uItemsPerTree"), itemCount);
    // The prototype's sky visibility grid (lib/sky_occlusion.glsl; absent without it: -1).
    glProgramUniform1i(id, glGetUniformLocation(id, "uSkyPrototype"), static_cast<GLint>(index));
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, kTreeItemBinding, items.id());
    glBindVertexArray(mesh.vao.id());
    // gl_InstanceID is a signed int: split the trees so that trees x items stays below 2^30.
    const GLint treesPerDraw = std::max<GLint>(1, (1 << 30) / itemCount);
    const GLint first = glGetUniformLocation(id, "uFirstTree");
    for (GLint t = 0; t < p.treeCount; t += treesPerDraw) {
        const GLint n = std::min(treesPerDraw, p.treeCount - t);
        glProgramUniform1i(id, first, p.firstTree + t);
        glDrawElementsInstanced(GL_TRIANGLES, mesh.indexCount, GL_UNSIGNED_INT, nullptr, n * itemCount);
    }
}

void TreePass::draw() const {
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, kTreeInstanceBinding, instances_.id());
    for (std::size_t i = 0; i < prototypes_.size(); ++i) {
        const PrototypeGpu& p = prototypes_[i];
        drawItems(branchProgram_, woodMesh_, p.segments, p.segmentCount, p, p.bark, i);
        drawItems(needleProgram_, needleMesh_, p.needles, p.needleCount, p, p.needle, i);
    }
}

} // namespace conifer::render
