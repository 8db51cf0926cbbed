#pragma once
// Loads GLSL from glsl/, resolves #include "lib/x.glsl" (each file once per program),
// prepends variant #defines, and reports compile/link errors with the original glsl file
// and line (the sources are joined with #line directives, one source-string number per file).
#include "gl/objects.hpp"

#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace conifer::gl {

// glsl/ root: $CONIFER_GLSL_DIR, else <exe>/../share/conifer/glsl (installed), else the
// source tree it was built from.
std::filesystem::path defaultGlslRoot();

// A shader compile or link error: what() names the glsl file(s) and line(s).
class ShaderError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

struct ShaderStageSource {
    std::string text;                    // joined source, ready for glShaderSource
    std::vector<std::string> fileNames;  // source-string number -> file, relative to the root
};

class ShaderLibrary {
public:
    explicit ShaderLibrary(std::filesystem::path root);

    // Builds a program from stage files (stage from the extension: .vert .frag .geom .comp)
    // with `#define NAME VALUE` lines inserted after #version for each entry of `defines`.
    Program program(const std::vector<std::string>& stageFiles,
                    const std::map<std::string, std::string>& defines = {}) const;

    // The preprocessed source of one stage, for inspection and tests.
    ShaderStageSource preprocess(const std::string& file,
                                 const std::map<std::string, std::string>& defines = {}) const;

    const std::filesystem::path& root() const { return root_; }

private:
    std::filesystem::path root_;
};

// Rewrites a driver's info log so that "0:12(5): error" (Mesa) or "0(12) : error" (NVIDIA)
// read "glsl/lib/needle.glsl:12:5: error". Exposed for tests.
std::string mapInfoLog(const std::string& log, const std::vector<std::string>& fileNames);

} // namespace conifer::gl
