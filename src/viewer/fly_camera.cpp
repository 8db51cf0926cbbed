#include "viewer/fly_camera.hpp"

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>

namespace conifer::viewer {

FlyCamera::FlyCamera(const CameraPose& start, float speed, FlySettings settings, HeightFunction ground)
    : settings_(settings), ground_(std::move(ground)) {
    setSpeed(speed);
    reset(start);
}

void FlyCamera::reset(const CameraPose& pose) {
    eye_ = pose.eye;
    const glm::vec3 d = pose.target - pose.eye;
    const float len = glm::length(d);
    focusDistanceWorld_ = len > 0 ? len : 1.0f;
    const glm::vec3 f = len > 0 ? d / len : glm::vec3(0, 0, -1);
    yaw_ = std::atan2(f.x, -f.z);
    pitch_ = std::clamp(std::asin(std::clamp(f.y, -1.0f, 1.0f)), -settings_.pitchLimitRadians,
                        settings_.pitchLimitRadians);
    fovYDegrees_ = pose.fovYDegrees;
}

void FlyCamera::setSpeed(float s) {
    speed_ = std::clamp(s, settings_.minSpeedWorld, settings_.maxSpeedWorld);
}

glm::vec3 FlyCamera::forward() const {
    return {std::sin(yaw_) * std::cos(pitch_), std::sin(pitch_), -std::cos(yaw_) * std::cos(pitch_)};
}

CameraPose FlyCamera::pose() const { return {eye_, eye_ + forward() * focusDistanceWorld_, fovYDegrees_}; }

void FlyCamera::keepAboveGround() {
    if (!ground_) return;
    const float floorY = ground_(eye_.x, eye_.z) + settings_.eyeAboveGroundWorld;
    if (std::isfinite(floorY)) eye_.y = std::max(eye_.y, floorY);
}

void FlyCamera::update(const FlyInput& in, float dt) {
    if (!(dt > 0)) dt = 0; // also NaN
    dt = std::min(dt, settings_.maxStepSeconds);

    // Look: dragging right turns right, dragging down looks down.
    if (in.looking) {
        yaw_ += settings_.lookRadiansPerPixel * in.lookDeltaPixels.x;
        yaw_ = std::remainder(yaw_, 2.0f * 3.14159265358979f); // bounded, same direction
        pitch_ = std::clamp(pitch_ - settings_.lookRadiansPerPixel * in.lookDeltaPixels.y,
                            -settings_.pitchLimitRadians, settings_.pitchLimitRadians);
    }
    // Speed on an exponential scale: equal wheel notches give equal ratios.
    if (in.scrollSteps != 0)
        setSpeed(speed_ * std::pow(settings_.speedStepFactor, static_cast<float>(in.scrollSteps)));

    // Motion: horizontal moves follow the view direction (flying), up/down follow world Y.
    const glm::vec3 f = forward();
    const glm::vec3 right = glm::normalize(glm::vec3(std::cos(yaw_), 0, std::sin(yaw_)));
    glm::vec3 move(0);
    if (in.forward) move += f;
    if (in.back) move -= f;
    if (in.right) move += right;
    if (in.left) move -= right;
    if (in.up) move.y += 1;
    if (in.down) move.y -= 1;
    const float len = glm::length(move);
    if (len > 1e-6f) {
        const float boost = in.fast ? settings_.fastFactor : 1.0f;
        // Distance = speed x time: the same at any frame rate.
        eye_ += move / len * (speed_ * boost * dt);
    }
    keepAboveGround();
}

} // namespace conifer::viewer
