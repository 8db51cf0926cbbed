#include "render/render_target.hpp"

#include "core/error.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace conifer::render {

int treeLayerSize(int frameSize, double fraction) {
    if (fraction >= 1.0) return frameSize;
    // 1e-6: 960 x (1/3) is 320, not 321.
    return std::clamp(static_cast<int>(std::ceil(frameSize * fraction - 1e-6)), 1, std::max(frameSize, 1));
}

RenderTarget::RenderTarget(int width, int height) { resize(width, height); }

void RenderTarget::resize(int width, int height) {
    if (width == width_ && height == height_ && fbo_) return;
    if (width < 0 || height < 0 || width > 16384 || height > 16384) {
        throw InputError("--size", "image size " + std::to_string(width) + "x" + std::to_string(height) +
                                       " outside 1x1 .. 16384x16384");
    }
    width_ = width;
    height_ = height;
    fbo_ = gl::Framebuffer::create();
    layerFbo_.reset();
    layerColor_.reset();
    reducedFbo_.reset();
    reducedColor_.reset();
    reducedDepth_.reset();
    reducedFraction_ = 0;
    if (width == 0 || height == 0) { // minimised window: keep an empty, unused target
        color_.reset();
        depth_.reset();
        return;
    }
    color_ = gl::Texture2D::create();
    glTextureStorage2D(color_.id(), 1, GL_RGBA32F, width, height);
    glTextureParameteri(color_.id(), GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTextureParameteri(color_.id(), GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    // A texture rather than a renderbuffer: the reduced tree layer reads it (the same depths).
    depth_ = gl::Texture2D::create();
    glTextureStorage2D(depth_.id(), 1, GL_DEPTH_COMPONENT32F, width, height);
    glTextureParameteri(depth_.id(), GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTextureParameteri(depth_.id(), GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    glNamedFramebufferTexture(fbo_.id(), GL_COLOR_ATTACHMENT0, color_.id(), 0);
    glNamedFramebufferTexture(fbo_.id(), GL_DEPTH_ATTACHMENT, depth_.id(), 0);
    if (glCheckNamedFramebufferStatus(fbo_.id(), GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
        throw std::runtime_error("render target: incomplete RGBA32F + depth framebuffer");
    }
}

void RenderTarget::bindForDrawing() const {
    glBindFramebuffer(GL_FRAMEBUFFER, fbo_.id());
    glViewport(0, 0, width_, height_);
}

TreeLayerTarget RenderTarget::treeLayer(double fraction) {
    if (width_ == 0 || height_ == 0) return {};
    if (!(fraction > 0 && fraction <= 1)) throw std::invalid_argument("tree layer fraction outside (0, 1]");
    const int lw = treeLayerSize(width_, fraction), lh = treeLayerSize(height_, fraction);
    if (lw != width_ || lh != height_) {
        if (!reducedFbo_ || reducedFraction_ != fraction) {
            reducedFraction_ = fraction;
            reducedColor_ = gl::Texture2D::create();
            glTextureStorage2D(reducedColor_.id(), 1, GL_RGBA32F, lw, lh);
            reducedDepth_ = gl::Texture2D::create();
            glTextureStorage2D(reducedDepth_.id(), 1, GL_DEPTH_COMPONENT32F, lw, lh);
            for (GLuint t : {reducedColor_.id(), reducedDepth_.id()}) {
                glTextureParameteri(t, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
                glTextureParameteri(t, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
                glTextureParameteri(t, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
                glTextureParameteri(t, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
            }
            reducedFbo_ = gl::Framebuffer::create();
            glNamedFramebufferTexture(reducedFbo_.id(), GL_COLOR_ATTACHMENT0, reducedColor_.id(), 0);
            glNamedFramebufferTexture(reducedFbo_.id(), GL_DEPTH_ATTACHMENT, reducedDepth_.id(), 0);
            if (glCheckNamedFramebufferStatus(reducedFbo_.id(), GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
                throw std::runtime_error("render target: incomplete reduced tree layer (RGBA32F + depth)");
        }
        TreeLayerTarget t{fbo_.id(), reducedFbo_.id(), reducedColor_.id(), width_, height_};
        t.layerWidth = lw;
        t.layerHeight = lh;
        t.layerDepthTexture = reducedDepth_.id();
        t.frameDepthTexture = depth_.id();
        return t;
    }
    if (!layerFbo_) {
        layerColor_ = gl::Texture2D::create();
        glTextureStorage2D(layerColor_.id(), 1, GL_RGBA32F, width_, height_);
        glTextureParameteri(layerColor_.id(), GL_TEXTURE_MIN_FILTER, GL_NEAREST);
        glTextureParameteri(layerColor_.id(), GL_TEXTURE_MAG_FILTER, GL_NEAREST);
        layerFbo_ = gl::Framebuffer::create();
        glNamedFramebufferTexture(layerFbo_.id(), GL_COLOR_ATTACHMENT0, layerColor_.id(), 0);
        glNamedFramebufferTexture(layerFbo_.id(), GL_DEPTH_ATTACHMENT, depth_.id(), 0);
        if (glCheckNamedFramebufferStatus(layerFbo_.id(), GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
            throw std::runtime_error("render target: incomplete tree layer (RGBA32F + the frame's depth)");
    }
    TreeLayerTarget t{fbo_.id(), layerFbo_.id(), layerColor_.id(), width_, height_};
    t.layerWidth = width_;
    t.layerHeight = height_;
    return t;
}

image::LinearImage RenderTarget::read() const {
    image::LinearImage image{width_, height_, std::vector<float>(static_cast<size_t>(width_) * height_ * 4)};
    if (width_ == 0 || height_ == 0) return image;
    std::vector<float> rows(image.rgba.size());
    glPixelStorei(GL_PACK_ALIGNMENT, 4);
    glGetTextureImage(color_.id(), 0, GL_RGBA, GL_FLOAT, static_cast<GLsizei>(rows.size() * sizeof(float)), rows.data());
    const size_t stride = static_cast<size_t>(width_) * 4;
    for (int y = 0; y < height_; ++y) { // GL rows go bottom to top
        std::copy_n(&rows[static_cast<size_t>(height_ - 1 - y) * stride], stride, &image.rgba[static_cast<size_t>(y) * stride]);
    }
    return image;
}

} // namespace conifer::render
