// Headless OpenGL 4.5 core through OSMesa, the second headless backend (optional at build
// time: OSMesa is gone from Mesa 25.1). Rendering goes to our own framebuffer objects; the
// OSMesa buffer is a 1x1 placeholder that MakeCurrent requires.
#include "platform/headless_backends.hpp"

#include "core/error.hpp"

#ifdef CONIFER_HAVE_OSMESA
#include <GL/osmesa.h>
#endif

namespace conifer::platform {

#ifdef CONIFER_HAVE_OSMESA
namespace {
class OsMesaContext final : public GlContext {
public:
    explicit OsMesaContext(OSMesaContext context) : context_(context) {
        makeCurrent();
        initialiseGl(reinterpret_cast<void* (*)(const char*)>(OSMesaGetProcAddress), "osmesa",
                     "OSMesa (OSMesaCreateContextAttribs, core profile)");
    }
    ~OsMesaContext() override { OSMesaDestroyContext(context_); }
    void makeCurrent() override {
        if (!OSMesaMakeCurrent(context_, placeholder_, GL_UNSIGNED_BYTE, 1, 1)) {
            throw GlUnavailable("osmesa: OSMesaMakeCurrent failed");
        }
    }

private:
    OSMesaContext context_;
    unsigned char placeholder_[4] = {};
};
} // namespace

std::unique_ptr<GlContext> createOsMesaContext(std::string& why) {
    const int attribs[] = {OSMESA_FORMAT,                OSMESA_RGBA,
                           OSMESA_DEPTH_BITS,            24,
                           OSMESA_PROFILE,               OSMESA_CORE_PROFILE,
                           OSMESA_CONTEXT_MAJOR_VERSION, 4,
                           OSMESA_CONTEXT_MINOR_VERSION, 5,
                           0};
    OSMesaContext context = OSMesaCreateContextAttribs(attribs, nullptr);
    if (!context) {
        why = "OSMesaCreateContextAttribs for OpenGL 4.5 core failed";
        return nullptr;
    }
    try {
        return std::make_unique<OsMesaContext>(context);
    } catch (const GlUnavailable& e) {
        why = e.what();
        return nullptr;
    }
}
#else
std::unique_ptr<GlContext> createOsMesaContext(std::string& why) {
    why = "not built (CONIFER_WITH_OSMESA=OFF or OSMesa not found)";
    return nullptr;
}
#endif

std::unique_ptr<GlContext> createHeadlessContext(Backend backend, std::string* whyFallback) {
    std::string why, all;
    if (backend == Backend::Auto || backend == Backend::Egl) {
        if (auto c = createEglContext(why)) {
            if (whyFallback) *whyFallback = all;
            return c;
        }
        all += "egl: " + why;
        if (backend == Backend::Egl) throw GlUnavailable("no usable OpenGL 4.5 context: " + all);
    }
    if (auto c = createOsMesaContext(why)) {
        if (whyFallback) *whyFallback = all;
        return c;
    }
    all += (all.empty() ? "" : "; ") + std::string("osmesa: ") + why;
    throw GlUnavailable("no usable OpenGL 4.5 context: " + all);
}

} // namespace conifer::platform
