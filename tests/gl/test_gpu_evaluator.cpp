// The GPU evaluator returns exactly what the probe shader computed, sample for sample.
#include "gl/gpu_evaluator.hpp"
#include "platform/gl_context.hpp"

#include <gtest/gtest.h>

using namespace conifer;

TEST(GpuEvaluatorGl, IdentityRoundTripsExactlyAcrossChunks) {
    auto context = platform::createHeadlessContext();
    gl::ShaderLibrary shaders{gl::defaultGlslRoot()};
    gl::GpuEvaluator eval{shaders, "probe/identity.frag", 2, 2};
    const size_t n = 1024 * 1024 + 1500; // more than one chunk, a partial last row
    std::vector<glm::vec4> a(n), b(n);
    for (size_t i = 0; i < n; ++i) {
        const float x = static_cast<float>(i);
        a[i] = {x, -x, 1.0f / (x + 1.0f), 1e-30f * x};
        b[i] = {1.0f, 2.0f, 3.0f, 4.0f};
    }
    const auto out = eval.evaluate({a, b});
    ASSERT_EQ(out.size(), 2u);
    ASSERT_EQ(out[0].size(), n);
    for (size_t i = 0; i < n; i += 997) {
        ASSERT_EQ(out[0][i], a[i]) << i;
        ASSERT_EQ(out[1][i], a[i] + b[i]) << i;
    }
    EXPECT_EQ(out[0][n - 1], a[n - 1]);
    EXPECT_TRUE(context->takeErrors().empty());
}
