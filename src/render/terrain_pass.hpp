#pragma once
// Draws the fractal relief: one static vertex/index buffer built once per scene.
#include "gl/objects.hpp"
#include "gl/shader_library.hpp"
#include "render/pass_variant.hpp"
#include "terrain/fractal_terrain.hpp"

namespace conifer::render {

class TerrainPass {
public:
    TerrainPass(const gl::ShaderLibrary& shaders, const terrain::FractalTerrain& terrain, const PassVariant& variant = {});
    void draw() const; // frame uniforms bound by the caller
    std::size_t triangleCount() const { return indexCount_ / 3; }
    std::size_t geometryBytes() const { return geometryBytes_; }

private:
    gl::Program program_;
    gl::VertexArray vao_;
    gl::Buffer vertices_, indices_;
    GLsizei indexCount_ = 0;
    std::size_t geometryBytes_ = 0;
};

} // namespace conifer::render
