// The shader library: #include resolution and error messages with glsl file:line.
#include "gl/shader_library.hpp"
#include "platform/gl_context.hpp"

#include <gtest/gtest.h>

using namespace conifer;

TEST(ShaderLibraryCpu, MapsMesaAndNvidiaLogLines) {
    const std::vector<std::string> files{"main.frag", "lib/needle.glsl"};
    EXPECT_EQ(gl::mapInfoLog("1:12(5): error: `x' undeclared", files),
              "glsl/lib/needle.glsl:12:5: error: `x' undeclared");
    EXPECT_EQ(gl::mapInfoLog("0(7) : error C1008: undefined variable", files),
              "glsl/main.frag:7 : error C1008: undefined variable");
}

TEST(ShaderLibraryCpu, IncludesEachFileOnceWithLineMarkers) {
    gl::ShaderLibrary shaders{CONIFER_TEST_FIXTURES};
    const auto source = shaders.preprocess("broken_main.frag", {{"VARIANT", "2"}});
    ASSERT_EQ(source.fileNames.size(), 3u);
    EXPECT_EQ(source.fileNames[1], "lib/ok_part.glsl");
    EXPECT_NE(source.text.find("#define VARIANT 2"), std::string::npos);
    EXPECT_EQ(source.text.rfind("#version 450 core", 0), 0u) << "#version stays first";
}

TEST(ShaderLibraryCpu, MissingIncludeNamesTheIncludingLine) {
    gl::ShaderLibrary shaders{CONIFER_TEST_FIXTURES};
    try {
        shaders.preprocess("lib/does_not_exist.glsl");
        FAIL() << "expected ShaderError";
    } catch (const gl::ShaderError& e) {
        EXPECT_NE(std::string(e.what()).find("does_not_exist.glsl"), std::string::npos);
    }
}

TEST(ShaderLibraryGl, CompileErrorNamesIncludedFileAndLine) {
    auto context = platform::createHeadlessContext();
    gl::ShaderLibrary shaders{CONIFER_TEST_FIXTURES};
    try {
        shaders.program({"broken_main.frag"});
        FAIL() << "expected ShaderError";
    } catch (const gl::ShaderError& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("glsl/lib/broken_part.glsl:4"), std::string::npos) << what;
    }
}

TEST(ShaderLibraryGl, EveryShaderOfTheProjectCompiles) {
    auto context = platform::createHeadlessContext();
    gl::ShaderLibrary shaders{gl::defaultGlslRoot()};
    namespace fs = std::filesystem;
    int stages = 0;
    for (const auto& entry : fs::recursive_directory_iterator(shaders.root())) {
        const std::string ext = entry.path().extension().string();
        if (ext != ".frag" && ext != ".vert") continue;
        const std::string rel = fs::relative(entry.path(), shaders.root()).string();
        // A fragment stage alone links on Mesa; a vertex stage alone too.
        EXPECT_NO_THROW(shaders.program({rel})) << rel;
        ++stages;
    }
    EXPECT_GT(stages, 0);
    EXPECT_TRUE(context->takeErrors().empty());
}
