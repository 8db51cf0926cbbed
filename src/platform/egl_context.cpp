// Headless OpenGL 4.5 core through EGL directly (GLFW 3.3 cannot start without DISPLAY):
// an EGL device (the GPU's, else Mesa's software device), else the surfaceless platform.
#include "platform/gl_context.hpp"
#include "platform/headless_backends.hpp"

#include "core/error.hpp"

#include <EGL/egl.h>
#include <EGL/eglext.h>

#include <algorithm>
#include <vector>

namespace conifer::platform {

namespace {

class EglContext final : public GlContext {
public:
    EglContext(EGLDisplay display, EGLContext context, const std::string& device)
        : display_(display), context_(context) {
        makeCurrent();
        initialiseGl(reinterpret_cast<void* (*)(const char*)>(eglGetProcAddress), "egl", device);
    }
    // The display stays initialised (EGL displays are per device and process, and
    // eglInitialize on an initialised display is a no-op): terminating it would unload the
    // driver, making every later context pay its start-up again, and leaving LeakSanitizer
    // with driver frames it can no longer name (tests/sanitizer/lsan.supp).
    ~EglContext() override {
        eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
        eglDestroyContext(display_, context_);
        eglReleaseThread();
    }
    void makeCurrent() override {
        if (!eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_)) {
            throw GlUnavailable("egl: eglMakeCurrent failed");
        }
    }

private:
    EGLDisplay display_;
    EGLContext context_;
};

bool hasExtension(const char* list, const std::string& name) {
    if (!list) return false;
    const std::string s = std::string(" ") + list + " ";
    return s.find(" " + name + " ") != std::string::npos;
}

// Creates a core 4.5 context on an initialised display; returns EGL_NO_CONTEXT on failure.
EGLContext createCoreContext(EGLDisplay display, std::string& why) {
    if (!eglBindAPI(EGL_OPENGL_API)) {
        why = "eglBindAPI(EGL_OPENGL_API) failed";
        return EGL_NO_CONTEXT;
    }
    const char* ext = eglQueryString(display, EGL_EXTENSIONS);
    if (!hasExtension(ext, "EGL_KHR_surfaceless_context")) {
        why = "display lacks EGL_KHR_surfaceless_context";
        return EGL_NO_CONTEXT;
    }
    const EGLint configAttribs[] = {EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_NONE};
    EGLConfig config = nullptr;
    EGLint count = 0;
    EGLConfig* configPtr = &config;
    if (!eglChooseConfig(display, configAttribs, configPtr, 1, &count) || count == 0) {
        config = nullptr; // EGL_KHR_no_config_context
        if (!hasExtension(ext, "EGL_KHR_no_config_context") &&
            !hasExtension(ext, "EGL_MESA_configless_context")) {
            why = "no EGL config with OpenGL";
            return EGL_NO_CONTEXT;
        }
    }
    const EGLint contextAttribs[] = {EGL_CONTEXT_MAJOR_VERSION, 4, EGL_CONTEXT_MINOR_VERSION, 5,
                                     EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                     EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
#ifndef NDEBUG
                                     EGL_CONTEXT_OPENGL_DEBUG, EGL_TRUE,
#endif
                                     EGL_NONE};
    EGLContext context = eglCreateContext(display, config, EGL_NO_CONTEXT, contextAttribs);
    if (context == EGL_NO_CONTEXT) why = "eglCreateContext for OpenGL 4.5 core failed";
    return context;
}

} // namespace

std::unique_ptr<GlContext> createEglContext(std::string& why) {
    const char* clientExt = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
    auto getPlatformDisplay = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
        eglGetProcAddress("eglGetPlatformDisplayEXT"));
    if (!getPlatformDisplay) {
        why = "EGL has no eglGetPlatformDisplayEXT";
        return nullptr;
    }
    struct Candidate {
        EGLenum platform;
        void* nativeDisplay;
        std::string device;
        int rank; // lower is better: a GPU device, then a software device, then surfaceless
    };
    std::vector<Candidate> candidates;
    if (hasExtension(clientExt, "EGL_EXT_device_enumeration") ||
        hasExtension(clientExt, "EGL_EXT_device_base")) {
        auto queryDevices = reinterpret_cast<PFNEGLQUERYDEVICESEXTPROC>(
            eglGetProcAddress("eglQueryDevicesEXT"));
        auto queryDeviceString = reinterpret_cast<PFNEGLQUERYDEVICESTRINGEXTPROC>(
            eglGetProcAddress("eglQueryDeviceStringEXT"));
        EGLDeviceEXT devices[16];
        EGLint count = 0;
        if (queryDevices && queryDevices(16, devices, &count)) {
            for (EGLint i = 0; i < count; ++i) {
                const char* devExt = queryDeviceString ? queryDeviceString(devices[i], EGL_EXTENSIONS) : nullptr;
                const bool software = hasExtension(devExt, "EGL_MESA_device_software");
                const std::string name = "EGL device " + std::to_string(i) +
                                         (software ? " (EGL_MESA_device_software)" : " (hardware)");
                candidates.push_back({EGL_PLATFORM_DEVICE_EXT, devices[i], name, software ? 1 : 0});
            }
        }
    }
    if (hasExtension(clientExt, "EGL_MESA_platform_surfaceless")) {
        candidates.push_back({EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY,
                              "EGL_PLATFORM_SURFACELESS_MESA", 2});
    }
    std::stable_sort(candidates.begin(), candidates.end(),
                     [](const Candidate& a, const Candidate& b) { return a.rank < b.rank; });
    why.clear();
    for (const Candidate& c : candidates) {
        EGLDisplay display = getPlatformDisplay(c.platform, c.nativeDisplay, nullptr);
        if (display == EGL_NO_DISPLAY) {
            why += c.device + ": no display; ";
            continue;
        }
        EGLint major = 0, minor = 0;
        if (!eglInitialize(display, &major, &minor)) {
            why += c.device + ": eglInitialize failed; ";
            continue;
        }
        std::string reason;
        EGLContext context = createCoreContext(display, reason);
        if (context == EGL_NO_CONTEXT) {
            why += c.device + ": " + reason + "; ";
            eglTerminate(display);
            continue;
        }
        try {
            return std::make_unique<EglContext>(display, context, c.device);
        } catch (const GlUnavailable& e) {
            why += c.device + ": " + e.what() + "; ";
        }
    }
    if (candidates.empty()) why = "no EGL device or surfaceless platform";
    return nullptr;
}

} // namespace conifer::platform
