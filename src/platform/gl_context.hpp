#pragma once
// A current OpenGL 4.5 core context, from one of the backends. This is the only folder
// that includes GLFW, EGL or OSMesa; the renderer sees GlContext alone.
#include <memory>
#include <string>
#include <vector>

namespace conifer::platform {

enum class Backend { Auto, Egl, OsMesa };

Backend parseBackend(const std::string& name); // "auto" | "egl" | "osmesa"; throws InputError
std::string backendName(Backend backend);
bool backendBuilt(Backend backend);           // OSMesa is optional at build time

struct GlInfo {
    std::string backend;  // "egl" | "osmesa" | "glfw"
    std::string device;   // e.g. the EGL device's extension that picked it
    std::string vendor, renderer, version, glslVersion;
};

// GL debug messages of severity medium/high and every GL error, kept per context (no
// globals), so that tests can fail on any of them.
struct DebugLog {
    std::vector<std::string> errors;
    std::vector<std::string> warnings;
    // When set, a GL error aborts at once (with the message), so that any GL error fails
    // the test that caused it. On in debug builds, or with CONIFER_GL_ERRORS_FATAL=1.
    bool errorsFatal = false;
};

class GlContext {
public:
    virtual ~GlContext() = default;
    virtual void makeCurrent() = 0;
    const GlInfo& info() const { return info_; }
    DebugLog& debugLog() { return *debugLog_; }
    // Errors collected so far, cleared; glGetError is drained too.
    std::vector<std::string> takeErrors();

protected:
    // Loads glad through `getProc`, fills info_, installs the KHR_debug callback.
    void initialiseGl(void* (*getProc)(const char*), std::string backend, std::string device);

    GlInfo info_;
    std::unique_ptr<DebugLog> debugLog_ = std::make_unique<DebugLog>();
};

// Creates a headless context and makes it current. Auto tries EGL (a device with
// EGL_MESA_device_software, or the GPU's, else the surfaceless platform) then OSMesa;
// `whyFallback` receives why earlier choices failed. Throws GlUnavailable.
std::unique_ptr<GlContext> createHeadlessContext(Backend backend = Backend::Auto,
                                                 std::string* whyFallback = nullptr);

} // namespace conifer::platform
