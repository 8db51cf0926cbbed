#pragma once
// One headless GL context and shader library per test executable.
#include "gl/gpu_evaluator.hpp"
#include "gl/shader_library.hpp"
#include "platform/headless_context.hpp"

#include <memory>

namespace conifer::shading_test {

struct Gpu {
    std::unique_ptr<platform::GlContext> context;
    std::unique_ptr<gl::ShaderLibrary> shaders;
    static Gpu& get() {
        static Gpu gpu = [] {
            Gpu g;
            g.context = platform::createHeadlessContext(platform::Backend::Auto);
            g.shaders = std::make_unique<gl::ShaderLibrary>(gl::defaultGlslRoot());
            return g;
        }();
        return gpu;
    }
};

} // namespace conifer::shading_test
