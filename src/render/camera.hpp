#pragma once
// A pinhole camera and its matrices; jitter shifts the image plane by a sub-pixel offset
// (for supersampled references). Depth is reversed Z in [0, 1]: near 1, far 0 (see
// cameraMatrices); the renderer clears depth to 0 and tests GL_GREATER.
#include <glm/mat4x4.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

namespace conifer::render {

struct CameraView {
    glm::vec3 eye{0, 0, 10};
    glm::vec3 target{0, 0, 0};
    float fovYDegrees = 45;
    float nearWorld = 0.1f;
    float farWorld = 5000;
};

struct CameraMatrices {
    glm::mat4 view, projection, viewProjection;
    float pixelAngle; // radians subtended by one pixel at the image centre (vertical)
    float tanHalfFov;
};

CameraMatrices cameraMatrices(const CameraView& camera, int width, int height,
                              glm::vec2 jitterPixels = {0, 0});

} // namespace conifer::render
