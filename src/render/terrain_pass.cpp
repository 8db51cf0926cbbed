#include "render/terrain_pass.hpp"

#include <glm/vec3.hpp>
#include <algorithm>
#include <vector>

namespace conifer::render {

TerrainPass::TerrainPass(const gl::ShaderLibrary& shaders, const terrain::FractalTerrain& terrain, const PassVariant& variant)
    : program_(shaders.program({"terrain.vert", "terrain.frag"}, variant.defines())), vao_(gl::VertexArray::create()),
      vertices_(gl::Buffer::create()), indices_(gl::Buffer::create()) {
    const terrain::TerrainMesh& mesh = terrain.mesh();
    std::vector<glm::vec3> interleaved;
    interleaved.reserve(mesh.positions.size() * 2);
    for (size_t i = 0; i < mesh.positions.size(); ++i) {
        interleaved.push_back(mesh.positions[i]);
        interleaved.push_back(mesh.normals[i]);
    }
    const auto vertexBytes = static_cast<GLsizeiptr>(interleaved.size() * sizeof(glm::vec3));
    const auto indexBytes = static_cast<GLsizeiptr>(mesh.indices.size() * sizeof(std::uint32_t));
    glNamedBufferStorage(vertices_.id(), vertexBytes, interleaved.data(), 0);
    glNamedBufferStorage(indices_.id(), indexBytes, mesh.indices.data(), 0);
    geometryBytes_ = static_cast<size_t>(vertexBytes + indexBytes);
    indexCount_ = static_cast<GLsizei>(mesh.indices.size());

    glVertexArrayVertexBuffer(vao_.id(), 0, vertices_.id(), 0, 2 * sizeof(glm::vec3));
    glVertexArrayElementBuffer(vao_.id(), indices_.id());
    glEnableVertexArrayAttrib(vao_.id(), 0);
    glVertexArrayAttribFormat(vao_.id(), 0, 3, GL_FLOAT, GL_FALSE, 0);
    glVertexArrayAttribBinding(vao_.id(), 0, 0);
    glEnableVertexArrayAttrib(vao_.id(), 1);
    glVertexArrayAttribFormat(vao_.id(), 1, 3, GL_FLOAT, GL_FALSE, sizeof(glm::vec3));
    glVertexArrayAttribBinding(vao_.id(), 1, 0);

    glProgramUniform2f(program_.id(), glGetUniformLocation(program_.id(), "uHeightRange"),
                       terrain.minHeight(), terrain.maxHeight());
    // Snow only on real mountains: the top fifth of a relief that rises over 50 m.
    const float snowline = std::max(0.8f * terrain.maxHeight(), 50.0f);
    glProgramUniform1f(program_.id(), glGetUniformLocation(program_.id(), "uSnowlineWorld"), snowline);
}

void TerrainPass::draw() const {
    glUseProgram(program_.id());
    glBindVertexArray(vao_.id());
    glDrawElements(GL_TRIANGLES, indexCount_, GL_UNSIGNED_INT, nullptr);
}

} // namespace conifer::render
