#include "gl/shader_library.hpp"

#include "core/data_dir.hpp"

#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <unistd.h>

namespace conifer::gl {

namespace fs = std::filesystem;

fs::path defaultGlslRoot() {
    return findDataDir("CONIFER_GLSL_DIR", "glsl", "lib", CONIFER_GLSL_SOURCE_DIR);
}

ShaderLibrary::ShaderLibrary(fs::path root) : root_(std::move(root)) {}

namespace {

std::string readFile(const fs::path& path, const std::string& includedFrom) {
    std::ifstream in(path, std::ios::binary);
    if (!in) {
        throw ShaderError((includedFrom.empty() ? std::string() : includedFrom + ": ") +
                          "cannot open glsl file " + path.string());
    }
    std::ostringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

struct Preprocessor {
    const fs::path& root;
    std::vector<std::string> files;
    std::set<std::string> included;
    std::ostringstream out;

    int fileIndex(const std::string& name) {
        files.push_back(name);
        return static_cast<int>(files.size()) - 1;
    }

    // Appends `name` with #line markers; `versionHook` runs after the #version line.
    void append(const std::string& name, const std::string& includedFrom,
                const std::map<std::string, std::string>* defines) {
        if (!included.insert(name).second) return; // each file once per program
        const std::string text = readFile(root / name, includedFrom);
        const int index = fileIndex(name);
        static const std::regex includeRe(R"(^\s*#\s*include\s*"([^"]+)\"\s*$)");
        std::istringstream lines(text);
        std::string line;
        int lineNo = 0;
        bool sawVersion = false;
        if (!defines) out << "#line 1 " << index << "\n";
        while (std::getline(lines, line)) {
            ++lineNo;
            std::smatch m;
            if (std::regex_match(line, m, includeRe)) {
                append(m[1].str(), name + ":" + std::to_string(lineNo), nullptr);
                out << "#line " << lineNo + 1 << " " << index << "\n";
                continue;
            }
            out << line << "\n";
            if (defines && !sawVersion && line.rfind("#version", 0) == 0) {
                sawVersion = true;
                for (const auto& [key, value] : *defines) out << "#define " << key << " " << value << "\n";
                out << "#line " << lineNo + 1 << " " << index << "\n";
            }
        }
        if (defines && !sawVersion) throw ShaderError(name + ":1: missing #version line");
    }
};

GLenum stageOf(const std::string& file) {
    const std::string ext = fs::path(file).extension().string();
    if (ext == ".vert") return GL_VERTEX_SHADER;
    if (ext == ".frag") return GL_FRAGMENT_SHADER;
    if (ext == ".geom") return GL_GEOMETRY_SHADER;
    if (ext == ".comp") return GL_COMPUTE_SHADER;
    throw ShaderError(file + ": unknown shader stage extension '" + ext + "'");
}

std::string infoLog(GLuint object, bool isProgram) {
    GLint length = 0;
    isProgram ? glGetProgramiv(object, GL_INFO_LOG_LENGTH, &length)
              : glGetShaderiv(object, GL_INFO_LOG_LENGTH, &length);
    std::string log(static_cast<size_t>(std::max(length, 1)), '\0');
    isProgram ? glGetProgramInfoLog(object, length, nullptr, log.data())
              : glGetShaderInfoLog(object, length, nullptr, log.data());
    while (!log.empty() && (log.back() == '\0' || log.back() == '\n')) log.pop_back();
    return log;
}

} // namespace

ShaderStageSource ShaderLibrary::preprocess(const std::string& file,
                                            const std::map<std::string, std::string>& defines) const {
    Preprocessor pp{root_, {}, {}, {}};
    pp.append(file, "", &defines);
    return {pp.out.str(), pp.files};
}

std::string mapInfoLog(const std::string& log, const std::vector<std::string>& fileNames) {
    // Mesa: "0:12(5): error: ..."; NVIDIA: "0(12) : error ...".
    static const std::regex mesaRe(R"((\d+):(\d+)\((\d+)\))");
    static const std::regex nvRe(R"(^(\d+)\((\d+)\))");
    std::istringstream lines(log);
    std::ostringstream out;
    std::string line;
    auto nameOf = [&](const std::string& index) {
        const size_t i = std::stoul(index);
        return i < fileNames.size() ? "glsl/" + fileNames[i] : "glsl source " + index;
    };
    while (std::getline(lines, line)) {
        std::smatch m;
        if (std::regex_search(line, m, mesaRe) && m.position(0) == 0) {
            line = nameOf(m[1]) + ":" + m[2].str() + ":" + m[3].str() + m.suffix().str();
        } else if (std::regex_search(line, m, nvRe)) {
            line = nameOf(m[1]) + ":" + m[2].str() + m.suffix().str();
        }
        out << line << "\n";
    }
    std::string s = out.str();
    if (!s.empty()) s.pop_back();
    return s;
}

Program ShaderLibrary::program(const std::vector<std::string>& stageFiles,
                               const std::map<std::string, std::string>& defines) const {
    Program program = Program::create();
    std::vector<Shader> shaders;
    std::string allFiles;
    for (const std::string& file : stageFiles) {
        const ShaderStageSource source = preprocess(file, defines);
        Shader shader(glCreateShader(stageOf(file)));
        const char* text = source.text.c_str();
        glShaderSource(shader.id(), 1, &text, nullptr);
        glCompileShader(shader.id());
        GLint ok = 0;
        glGetShaderiv(shader.id(), GL_COMPILE_STATUS, &ok);
        if (!ok) {
            throw ShaderError("compile error in glsl/" + file + ":\n" +
                              mapInfoLog(infoLog(shader.id(), false), source.fileNames));
        }
        glAttachShader(program.id(), shader.id());
        shaders.push_back(std::move(shader));
        allFiles += (allFiles.empty() ? "" : " + ") + ("glsl/" + file);
    }
    glLinkProgram(program.id());
    GLint ok = 0;
    glGetProgramiv(program.id(), GL_LINK_STATUS, &ok);
    if (!ok) throw ShaderError("link error in " + allFiles + ":\n" + infoLog(program.id(), true));
    for (const Shader& s : shaders) glDetachShader(program.id(), s.id());
    return program;
}

} // namespace conifer::gl
