#pragma once
// The app's own framebuffer: linear RGBA32F colour (radiance, alpha) and 32-bit float depth
// (reversed Z).
// Every backend renders into one of these; a window only presents it.
#include "gl/objects.hpp"
#include "image/image_file.hpp"

namespace conifer::render {

// Level 4's tree layer (render/lod_pass.hpp): an RGBA32F colour, cleared by the pass that
// draws it, in a framebuffer of its own. At full resolution it shares the frame's depth, so the
// terrain and the opaque wood drawn before still hide the crowns behind them. At a fraction of
// the frame's resolution (`lod.crown_resolution`, docs/lod.md "The tree layer at reduced
// resolution") it has a depth of its own, the farthest of the frame's depths under each of its
// texels (written by the pass), and the composite upsamples it along the frame's depth edges.
struct TreeLayerTarget {
    GLuint frameFramebuffer = 0; // the frame's colour and depth
    GLuint layerFramebuffer = 0; // the layer's colour and depth (the frame's at full resolution)
    GLuint layerTexture = 0;
    int width = 0, height = 0;   // the frame's size
    // Reduced resolution only (reduced()): the layer's size, its depth texture, the frame's
    // depth texture, and the frame uniforms of the layer's viewport (set by FrameRenderer).
    int layerWidth = 0, layerHeight = 0;
    GLuint layerDepthTexture = 0, frameDepthTexture = 0;
    GLuint frameUniforms = 0, layerUniforms = 0;
    bool reduced() const { return layerDepthTexture != 0; }
};

// The tree layer's size for `fraction` of the frame's resolution per axis, in (0, 1]: at least
// one texel, and the whole frame for a fraction of 1.
int treeLayerSize(int frameSize, double fraction);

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
    // The frame's depth (reversed Z), a texture the tree layer's passes read.
    GLuint depthTexture() const { return depth_.id(); }
    // The tree layer at `fraction` of the frame's resolution per axis, made on first use (and
    // again after a resize or for another fraction); 1: the frame's size and depth.
    TreeLayerTarget treeLayer(double fraction = 1.0);

private:
    int width_ = 0, height_ = 0;
    gl::Framebuffer fbo_;
    gl::Texture2D color_;
    gl::Texture2D depth_;
    gl::Framebuffer layerFbo_;
    gl::Texture2D layerColor_;
    // The reduced-resolution layer (its own colour and depth), for reducedFraction_.
    double reducedFraction_ = 0;
    gl::Framebuffer reducedFbo_;
    gl::Texture2D reducedColor_, reducedDepth_;
};

} // namespace conifer::render
