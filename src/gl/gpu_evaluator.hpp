#pragma once
// Evaluates a GLSL function over many inputs on the GPU, exactly as the renderer's shaders
// run it: each sample is up to four vec4 inputs, stored in RGBA32F textures; a probe
// fragment shader (glsl/probe/*.frag, with lib/probe_io.glsl) writes up to four vec4
// outputs into RGBA32F attachments, read back exactly. Used by `conifer probe` and tests.
#include "gl/objects.hpp"
#include "gl/shader_library.hpp"

#include <glm/vec4.hpp>
#include <string>
#include <vector>

namespace conifer::gl {

class GpuEvaluator {
public:
    GpuEvaluator(const ShaderLibrary& shaders, const std::string& probeFile, int inputCount,
                 int outputCount, const std::map<std::string, std::string>& defines = {});

    void setUniform(const std::string& name, float value);
    void setUniform(const std::string& name, int value);

    // inputs[k][i] is input k of sample i (all the same length); returns out[j][i].
    std::vector<std::vector<glm::vec4>> evaluate(const std::vector<std::vector<glm::vec4>>& inputs);

    GLuint program() const { return program_.id(); }

private:
    Program program_;
    VertexArray emptyVao_;
    int inputCount_;
    int outputCount_;
};

} // namespace conifer::gl
