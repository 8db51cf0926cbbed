// GL context creation per headless backend (needs Mesa's EGL / OSMesa).
#include "core/error.hpp"
#include "platform/gl_context.hpp"

#include <glad/gl.h>
#include <gtest/gtest.h>

using namespace conifer;

TEST(ContextGl, EglGivesCore45) {
    auto context = platform::createHeadlessContext(platform::Backend::Egl);
    ASSERT_NE(context, nullptr);
    EXPECT_EQ(context->info().backend, "egl");
    GLint major = 0, minor = 0, profile = 0;
    glGetIntegerv(GL_MAJOR_VERSION, &major);
    glGetIntegerv(GL_MINOR_VERSION, &minor);
    glGetIntegerv(GL_CONTEXT_PROFILE_MASK, &profile);
    EXPECT_GE(major * 10 + minor, 45);
    EXPECT_TRUE(profile & GL_CONTEXT_CORE_PROFILE_BIT);
    EXPECT_FALSE(context->info().renderer.empty());
    EXPECT_TRUE(context->takeErrors().empty());
}

#ifdef CONIFER_HAVE_OSMESA
TEST(ContextGl, OsMesaGivesCore45) {
    auto context = platform::createHeadlessContext(platform::Backend::OsMesa);
    ASSERT_NE(context, nullptr);
    EXPECT_EQ(context->info().backend, "osmesa");
    GLint major = 0, minor = 0;
    glGetIntegerv(GL_MAJOR_VERSION, &major);
    glGetIntegerv(GL_MINOR_VERSION, &minor);
    EXPECT_GE(major * 10 + minor, 45);
    EXPECT_TRUE(context->takeErrors().empty());
}
#endif

TEST(ContextGl, DebugCallbackRecordsGlErrors) {
    auto context = platform::createHeadlessContext();
    context->debugLog().errorsFatal = false; // this test makes an error on purpose
    glBindBuffer(GL_ARRAY_BUFFER, 123456u); // not a buffer name: GL_INVALID_OPERATION
    const auto errors = context->takeErrors();
    EXPECT_FALSE(errors.empty());
    EXPECT_TRUE(context->takeErrors().empty()) << "takeErrors clears the log";
}

TEST(ContextCpu, UnknownBackendNameIsBadInput) {
    EXPECT_THROW(platform::parseBackend("vulkan"), InputError);
    EXPECT_EQ(platform::parseBackend("osmesa"), platform::Backend::OsMesa);
}

TEST(ContextGl, GlErrorsAreFatalWhenAsked) {
    // Any GL error aborts the process that made it: the test that caused it fails.
    EXPECT_DEATH(
        {
            auto context = platform::createHeadlessContext();
            context->debugLog().errorsFatal = true;
            glBindBuffer(GL_ARRAY_BUFFER, 123456u);
        },
        "fatal GL error");
}
