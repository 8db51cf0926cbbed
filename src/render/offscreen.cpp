#include "render/offscreen.hpp"

#include <cmath>

namespace conifer::render {

glm::vec2 subpixelOffset(int i, int n) {
    if (n <= 1) return {0, 0};
    // R2: the plastic number's inverse powers.
    constexpr double g = 1.32471795724474602596;
    const double a1 = 1.0 / g, a2 = 1.0 / (g * g);
    const double x = std::fmod(0.5 + a1 * i, 1.0), y = std::fmod(0.5 + a2 * i, 1.0);
    return {static_cast<float>(x - 0.5), static_cast<float>(y - 0.5)};
}

Supersampler::Supersampler(const gl::ShaderLibrary& shaders)
    : accumulate_(shaders.program({"fullscreen.vert", "accumulate.frag"})),
      emptyVao_(gl::VertexArray::create()) {}

image::LinearImage Supersampler::render(FrameRenderer& renderer, const CameraView& camera, int width,
                                        int height, int samples,
                                        const std::function<void(int, int)>& progress) {
    RenderTarget sample(width, height);
    if (samples <= 1) {
        renderer.render(camera, sample);
        if (progress) progress(1, 1);
        return sample.read();
    }
    RenderTarget sum(width, height);
    sum.bindForDrawing();
    const float zero[4] = {0, 0, 0, 0};
    glClearNamedFramebufferfv(sum.framebuffer(), GL_COLOR, 0, zero);
    glProgramUniform1f(accumulate_.id(), glGetUniformLocation(accumulate_.id(), "uWeight"), 1.0f / static_cast<float>(samples));
    glProgramUniform1i(accumulate_.id(), glGetUniformLocation(accumulate_.id(), "uSample"), 0);
    for (int i = 0; i < samples; ++i) {
        renderer.render(camera, sample, subpixelOffset(i, samples));
        sum.bindForDrawing();
        glDisable(GL_DEPTH_TEST);
        glEnable(GL_BLEND);
        glBlendFunc(GL_ONE, GL_ONE);
        glBlendEquation(GL_FUNC_ADD);
        glUseProgram(accumulate_.id());
        glBindTextureUnit(0, sample.colorTexture());
        glBindVertexArray(emptyVao_.id());
        glDrawArrays(GL_TRIANGLES, 0, 3);
        glDisable(GL_BLEND);
        if (progress) {
            glFinish();
            progress(i + 1, samples);
        }
    }
    return sum.read();
}

} // namespace conifer::render
