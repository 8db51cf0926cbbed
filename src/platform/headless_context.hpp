#pragma once
// createHeadlessContext() and the GlContext it returns (see gl_context.hpp).
#include "platform/gl_context.hpp"
