#include "platform/gl_context.hpp"

#include "core/error.hpp"

#include <glad/gl.h>

#include <cstdio>
#include <cstdlib>

namespace conifer::platform {

Backend parseBackend(const std::string& name) {
    if (name == "auto") return Backend::Auto;
    if (name == "egl") return Backend::Egl;
    if (name == "osmesa") return Backend::OsMesa;
    throw InputError("--backend", "unknown backend '" + name + "' (expected auto, egl or osmesa)");
}

std::string backendName(Backend backend) {
    switch (backend) {
    case Backend::Auto: return "auto";
    case Backend::Egl: return "egl";
    case Backend::OsMesa: return "osmesa";
    }
    return "?";
}

bool backendBuilt(Backend backend) {
#ifdef CONIFER_HAVE_OSMESA
    (void)backend;
    return true;
#else
    return backend != Backend::OsMesa;
#endif
}

namespace {
void GLAPIENTRY debugCallback(GLenum source, GLenum type, GLuint id, GLenum severity, GLsizei,
                              const GLchar* message, const void* user) {
    auto* log = static_cast<DebugLog*>(const_cast<void*>(user));
    const std::string text = "GL debug [id " + std::to_string(id) + "]: " + message;
    if (type == GL_DEBUG_TYPE_ERROR || severity == GL_DEBUG_SEVERITY_HIGH) {
        log->errors.push_back(text);
        // API errors only: a shader that fails to compile is reported as an error too, but
        // the shader library turns that into a ShaderError naming the glsl file and line.
        if (log->errorsFatal && type == GL_DEBUG_TYPE_ERROR && source == GL_DEBUG_SOURCE_API) {
            std::fprintf(stderr, "conifer: fatal GL error: %s\n", text.c_str());
            std::abort();
        }
    } else if (severity == GL_DEBUG_SEVERITY_MEDIUM) {
        log->warnings.push_back(text);
    }
}

std::string glString(GLenum name) {
    const auto* s = reinterpret_cast<const char*>(glGetString(name));
    return s ? s : "";
}
} // namespace

void GlContext::initialiseGl(void* (*getProc)(const char*), std::string backend,
                             std::string device) {
    const int version = gladLoadGL(reinterpret_cast<GLADloadfunc>(getProc));
    if (version == 0) throw GlUnavailable(backend + ": failed to load OpenGL functions");
    if (GLAD_VERSION_MAJOR(version) < 4 ||
        (GLAD_VERSION_MAJOR(version) == 4 && GLAD_VERSION_MINOR(version) < 5)) {
        throw GlUnavailable(backend + ": OpenGL 4.5 needed, got " +
                            std::to_string(GLAD_VERSION_MAJOR(version)) + "." +
                            std::to_string(GLAD_VERSION_MINOR(version)));
    }
    info_ = {std::move(backend), std::move(device), glString(GL_VENDOR), glString(GL_RENDERER),
             glString(GL_VERSION), glString(GL_SHADING_LANGUAGE_VERSION)};
#ifndef NDEBUG
    debugLog_->errorsFatal = true;
#endif
    if (const char* fatal = std::getenv("CONIFER_GL_ERRORS_FATAL"); fatal && *fatal) {
        debugLog_->errorsFatal = std::string(fatal) == "1";
    }
    if (GLAD_GL_KHR_debug) {
        glEnable(GL_DEBUG_OUTPUT);
        glEnable(GL_DEBUG_OUTPUT_SYNCHRONOUS);
        glDebugMessageCallback(debugCallback, debugLog_.get());
    }
}

std::vector<std::string> GlContext::takeErrors() {
    for (GLenum e = glGetError(); e != GL_NO_ERROR; e = glGetError()) {
        debugLog_->errors.push_back("glGetError: 0x" + [&] {
            char buf[16];
            std::snprintf(buf, sizeof buf, "%04X", e);
            return std::string(buf);
        }());
    }
    std::vector<std::string> out;
    out.swap(debugLog_->errors);
    return out;
}

} // namespace conifer::platform
