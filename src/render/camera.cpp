#include "render/camera.hpp"

#include <cmath>
#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>

namespace conifer::render {

CameraMatrices cameraMatrices(const CameraView& c, int width, int height, glm::vec2 jitter) {
    const glm::vec3 forward = glm::normalize(c.target - c.eye);
    // Looking straight up or down: pick another up vector than +Y.
    const glm::vec3 up = std::abs(forward.y) > 0.999f ? glm::vec3(0, 0, -1) : glm::vec3(0, 1, 0);
    CameraMatrices m;
    m.view = glm::lookAt(c.eye, c.target, up);
    const float aspect = static_cast<float>(width) / static_cast<float>(std::max(height, 1));
    // Reversed Z in a [0, 1] depth range (glClipControl ZERO_TO_ONE, float depth, GL_GREATER):
    // depth precision is then nearly uniform in log distance. With a 24-bit buffer and near
    // 0.1 m the depth step at 300 m is 5 cm, far more than a needle's radius, so the back
    // faces of far needles showed through the front ones in the level-0 reference.
    m.projection = glm::perspectiveRH_ZO(glm::radians(c.fovYDegrees), aspect, c.nearWorld, c.farWorld);
    glm::mat4 reverseDepth(1.0f);
    reverseDepth[2][2] = -1.0f; // z_clip' = w_clip - z_clip
    reverseDepth[3][2] = 1.0f;
    m.projection = reverseDepth * m.projection;
    // A sub-pixel shift of the image plane: NDC spans 2 over the viewport.
    m.projection[2][0] += 2.0f * jitter.x / static_cast<float>(std::max(width, 1));
    m.projection[2][1] += 2.0f * jitter.y / static_cast<float>(std::max(height, 1));
    m.viewProjection = m.projection * m.view;
    m.tanHalfFov = std::tan(glm::radians(c.fovYDegrees) * 0.5f);
    m.pixelAngle = 2.0f * m.tanHalfFov / static_cast<float>(std::max(height, 1));
    return m;
}

} // namespace conifer::render
