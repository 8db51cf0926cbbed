#include "gl/gpu_evaluator.hpp"

#include <algorithm>
#include <stdexcept>

namespace conifer::gl {

namespace {
constexpr int kMaxSlots = 4;
constexpr int kRowWidth = 1024;           // samples per texture row
constexpr size_t kChunk = 1024 * 1024;    // samples per draw: bounds memory for 10^7 inputs
} // namespace

GpuEvaluator::GpuEvaluator(const ShaderLibrary& shaders, const std::string& probeFile,
                           int inputCount, int outputCount,
                           const std::map<std::string, std::string>& defines)
    : program_(shaders.program({"fullscreen.vert", probeFile}, defines)),
      emptyVao_(VertexArray::create()), inputCount_(inputCount), outputCount_(outputCount) {
    if (inputCount < 0 || inputCount > kMaxSlots || outputCount < 1 || outputCount > kMaxSlots) {
        throw std::invalid_argument("GpuEvaluator: 0..4 inputs and 1..4 outputs");
    }
    glUseProgram(program_.id());
    for (int k = 0; k < kMaxSlots; ++k) {
        const GLint loc = glGetUniformLocation(program_.id(), ("uProbeInput" + std::to_string(k)).c_str());
        if (loc >= 0) glUniform1i(loc, k);
    }
}

void GpuEvaluator::setUniform(const std::string& name, float value) {
    glProgramUniform1f(program_.id(), glGetUniformLocation(program_.id(), name.c_str()), value);
}

void GpuEvaluator::setUniform(const std::string& name, int value) {
    glProgramUniform1i(program_.id(), glGetUniformLocation(program_.id(), name.c_str()), value);
}

std::vector<std::vector<glm::vec4>>
GpuEvaluator::evaluate(const std::vector<std::vector<glm::vec4>>& inputs) {
    if (static_cast<int>(inputs.size()) != inputCount_) {
        throw std::invalid_argument("GpuEvaluator: wrong number of input arrays");
    }
    const size_t count = inputs.empty() ? 0 : inputs[0].size();
    for (const auto& in : inputs) {
        if (in.size() != count) throw std::invalid_argument("GpuEvaluator: input sizes differ");
    }
    std::vector<std::vector<glm::vec4>> out(static_cast<size_t>(outputCount_),
                                            std::vector<glm::vec4>(count));
    GLint previousFbo = 0;
    glGetIntegerv(GL_DRAW_FRAMEBUFFER_BINDING, &previousFbo);
    for (size_t begin = 0; begin < count; begin += kChunk) {
        const size_t n = std::min(kChunk, count - begin);
        const int width = static_cast<int>(std::min<size_t>(n, kRowWidth));
        const int height = static_cast<int>((n + width - 1) / width);
        const size_t padded = static_cast<size_t>(width) * height;

        std::vector<Texture2D> inputTextures;
        std::vector<glm::vec4> staging(padded, glm::vec4(0.0f));
        for (int k = 0; k < inputCount_; ++k) {
            std::copy_n(inputs[k].begin() + static_cast<std::ptrdiff_t>(begin), n, staging.begin());
            Texture2D tex = Texture2D::create();
            glTextureStorage2D(tex.id(), 1, GL_RGBA32F, width, height);
            glTextureParameteri(tex.id(), GL_TEXTURE_MIN_FILTER, GL_NEAREST);
            glTextureParameteri(tex.id(), GL_TEXTURE_MAG_FILTER, GL_NEAREST);
            glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
            glTextureSubImage2D(tex.id(), 0, 0, 0, width, height, GL_RGBA, GL_FLOAT, staging.data());
            glBindTextureUnit(static_cast<GLuint>(k), tex.id());
            inputTextures.push_back(std::move(tex));
        }
        Framebuffer fbo = Framebuffer::create();
        std::vector<Texture2D> outputTextures;
        std::vector<GLenum> drawBuffers;
        for (int j = 0; j < outputCount_; ++j) {
            Texture2D tex = Texture2D::create();
            glTextureStorage2D(tex.id(), 1, GL_RGBA32F, width, height);
            glNamedFramebufferTexture(fbo.id(), GL_COLOR_ATTACHMENT0 + j, tex.id(), 0);
            drawBuffers.push_back(GL_COLOR_ATTACHMENT0 + j);
            outputTextures.push_back(std::move(tex));
        }
        glNamedFramebufferDrawBuffers(fbo.id(), outputCount_, drawBuffers.data());
        if (glCheckNamedFramebufferStatus(fbo.id(), GL_DRAW_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
            throw std::runtime_error("GpuEvaluator: incomplete float framebuffer");
        }
        glBindFramebuffer(GL_DRAW_FRAMEBUFFER, fbo.id());
        glViewport(0, 0, width, height);
        glDisable(GL_DEPTH_TEST);
        glDisable(GL_BLEND);
        glUseProgram(program_.id());
        glBindVertexArray(emptyVao_.id());
        glDrawArrays(GL_TRIANGLES, 0, 3);
        glPixelStorei(GL_PACK_ALIGNMENT, 4);
        for (int j = 0; j < outputCount_; ++j) {
            glGetTextureImage(outputTextures[j].id(), 0, GL_RGBA, GL_FLOAT,
                              static_cast<GLsizei>(padded * sizeof(glm::vec4)), staging.data());
            std::copy_n(staging.begin(), n, out[j].begin() + static_cast<std::ptrdiff_t>(begin));
        }
    }
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, static_cast<GLuint>(previousFbo));
    return out;
}

} // namespace conifer::gl
