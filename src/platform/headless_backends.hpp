#pragma once
// Internal: one factory per headless backend; each returns nullptr and says why on failure.
#include "platform/gl_context.hpp"

namespace conifer::platform {
std::unique_ptr<GlContext> createEglContext(std::string& why);
std::unique_ptr<GlContext> createOsMesaContext(std::string& why);
} // namespace conifer::platform
