#pragma once
// Per-frame uniforms shared by every pass, written once per frame into one uniform buffer
// (binding 0). glsl/lib/frame.glsl declares the same block; the static_assert and the
// FrameUniformsGl test keep the two layouts in step (std140).
#include <glm/mat4x4.hpp>
#include <glm/vec4.hpp>

namespace conifer::render {

constexpr int kMaxSuns = 4;
constexpr unsigned kFrameUniformBinding = 0;

struct alignas(16) FrameUniforms {
    glm::mat4 viewProjection;
    glm::mat4 inverseViewProjection;
    glm::vec4 eyeWorld;                 // xyz eye position
    glm::vec4 sunDirToLight[kMaxSuns];  // xyz unit, towards the light
    glm::vec4 sunRadiance[kMaxSuns];    // rgb colour * intensity
    glm::vec4 skyAmbient;               // rgb uniform sky radiance * intensity
    glm::vec4 skyZenith;                // background gradient, linear rgb
    glm::vec4 skyHorizon;
    glm::vec4 viewport;                 // width, height, pixel angle (rad), tan(fov/2)
    glm::ivec4 counts;                  // x: number of suns
};
static_assert(sizeof(FrameUniforms) == 2 * 64 + 16 + 2 * kMaxSuns * 16 + 4 * 16 + 16,
              "FrameUniforms must match glsl/lib/frame.glsl (std140)");

} // namespace conifer::render
