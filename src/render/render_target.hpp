#pragma once
// The app's own framebuffer: linear RGBA32F colour (radiance, alpha) and 32-bit float depth
// (reversed Z).
// Every backend renders into one of these; a window only presents it.
#include "gl/objects.hpp"
#include "image/image_file.hpp"

namespace conifer::render {

// Level 4's tree layer (render/lod_pass.hpp): an RGBA32F colour of the frame's size, cleared
// by the pass that draws it, in a framebuffer of its own that shares the frame's depth, so the
// terrain and the opaque wood drawn before still hide the crowns behind them.
struct TreeLayerTarget {
    GLuint frameFramebuffer = 0; // the frame's colour and depth
    GLuint layerFramebuffer = 0; // the layer's colour and the frame's depth
    GLuint layerTexture = 0;
    int width = 0, height = 0;
};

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
    // The tree layer, made on first use (and again after a resize).
    TreeLayerTarget treeLayer();

private:
    int width_ = 0, height_ = 0;
    gl::Framebuffer fbo_;
    gl::Texture2D color_;
    gl::Renderbuffer depth_;
    gl::Framebuffer layerFbo_;
    gl::Texture2D layerColor_;
};

} // namespace conifer::render
