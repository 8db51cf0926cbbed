#pragma once
// A gtest fixture for GL test suites: one headless context and one shader library for the
// whole suite (context creation costs ~10 ms on llvmpipe, shader compiles more), and every GL
// error a test caused reported as a failure of that test.
#include "gl/shader_library.hpp"
#include "platform/gl_context.hpp"

#include <gtest/gtest.h>
#include <memory>

namespace conifer::testing {

class GlSuite : public ::testing::Test {
protected:
    static void SetUpTestSuite() {
        context_ = platform::createHeadlessContext().release();
        shaders_ = new gl::ShaderLibrary(gl::defaultGlslRoot());
    }
    static void TearDownTestSuite() {
        delete shaders_;
        delete context_;
        shaders_ = nullptr;
        context_ = nullptr;
    }
    void TearDown() override {
        for (const auto& e : context_->takeErrors()) ADD_FAILURE() << "GL: " << e;
    }

    inline static platform::GlContext* context_ = nullptr;
    inline static gl::ShaderLibrary* shaders_ = nullptr;
};

} // namespace conifer::testing
