#pragma once
// The app's own framebuffer: linear RGBA32F colour (radiance, alpha) and 32-bit float depth
// (reversed Z).
// Every backend renders into one of these; a window only presents it.
#include "gl/objects.hpp"
#include "image/image_file.hpp"

namespace conifer::render {

class RenderTarget {
public:
    RenderTarget(int width, int height);
    void resize(int width, int height); // no-op for the same size; 0x0 is kept as empty
    void bindForDrawing() const;
    int width() const { return width_; }
    int height() const { return height_; }
    GLuint framebuffer() const { return fbo_.id(); }
    GLuint colorTexture() const { return color_.id(); }
    // Exact readback: pack alignment 4 on float rows, rows flipped to top-to-bottom.
    image::LinearImage read() const;

private:
    int width_ = 0, height_ = 0;
    gl::Framebuffer fbo_;
    gl::Texture2D color_;
    gl::Renderbuffer depth_;
};

} // namespace conifer::render
