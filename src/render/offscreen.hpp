#pragma once
// Offscreen frames: one sample per pixel, or N jittered sub-pixel samples averaged in
// linear float on the GPU (the supersampled references the LOD levels are measured against).
#include "render/frame_renderer.hpp"

#include <functional>

namespace conifer::render {

// Sub-pixel offset of sample i of n, in [-0.5, 0.5)^2: the R2 low-discrepancy sequence
// (Roberts 2018); sample 0 of 1 is the pixel centre. Deterministic.
glm::vec2 subpixelOffset(int i, int n);

class Supersampler {
public:
    Supersampler(const gl::ShaderLibrary& shaders);
    // `progress(done, total)` is called after each sample.
    image::LinearImage render(FrameRenderer& renderer, const CameraView& camera, int width,
                              int height, int samples,
                              const std::function<void(int, int)>& progress = {});

private:
    gl::Program accumulate_;
    gl::VertexArray emptyVao_;
};

} // namespace conifer::render
