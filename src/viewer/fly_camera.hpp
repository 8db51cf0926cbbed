#pragma once
// The free-flight camera of `conifer view`, as pure logic: a FlyInput (what the keys and the
// mouse say this frame) and the frame time in, a camera pose out. No GL, no window: the
// tests drive it exactly as the window does.
//
// Conventions: world space, metres, Y up. Yaw 0 looks along -Z, yaw grows towards +X;
// forward = (sin yaw cos pitch, sin pitch, -cos yaw cos pitch).
#include <functional>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

namespace conifer::viewer {

struct CameraPose {
    glm::vec3 eye{0, 0, 10};
    glm::vec3 target{0, 0, 0};
    float fovYDegrees = 45;
};

// One frame of input, already filtered (input that the GUI wants never gets here).
struct FlyInput {
    bool forward = false, back = false, left = false, right = false;
    bool up = false, down = false; // along world Y, not the view's up
    bool fast = false;             // Shift
    bool looking = false;          // right mouse button held, or the cursor captured
    glm::vec2 lookDeltaPixels{0, 0}; // cursor motion this frame, +x right, +y down
    double scrollSteps = 0;          // wheel notches this frame, + faster
};

struct FlySettings {
    float lookRadiansPerPixel = 0.003f;
    float speedStepFactor = 1.25f;      // each wheel notch multiplies the speed by this
    float minSpeedWorld = 0.25f;        // metres per second
    float maxSpeedWorld = 4000.0f;
    float fastFactor = 4.0f;            // Shift
    float pitchLimitRadians = 1.5533430f; // 89 degrees: short of the pole, where yaw degenerates
    float eyeAboveGroundWorld = 1.5f;   // a standing observer's eye height
    float maxStepSeconds = 0.25f;       // a stall (window drag, breakpoint) must not teleport
};

// Height of the ground at (xWorld, zWorld); empty: no ground.
using HeightFunction = std::function<float(float xWorld, float zWorld)>;

class FlyCamera {
public:
    explicit FlyCamera(const CameraPose& start, float speedWorldPerSecond = 20.0f,
                       FlySettings settings = {}, HeightFunction ground = {});

    // Home: back to this pose (the scene's camera), speed kept.
    void reset(const CameraPose& pose);
    // Advances by dtSeconds (clamped to [0, maxStepSeconds]): look, then speed, then motion,
    // then the ground constraint.
    void update(const FlyInput& input, float dtSeconds);

    CameraPose pose() const;
    glm::vec3 eye() const { return eye_; }
    glm::vec3 forward() const; // unit
    float yawRadians() const { return yaw_; }
    float pitchRadians() const { return pitch_; }
    float speedWorldPerSecond() const { return speed_; }
    void setSpeed(float speedWorldPerSecond);
    void setGround(HeightFunction ground) { ground_ = std::move(ground); }
    const FlySettings& settings() const { return settings_; }

private:
    void keepAboveGround();

    FlySettings settings_;
    HeightFunction ground_;
    glm::vec3 eye_{0};
    float yaw_ = 0, pitch_ = 0;
    float focusDistanceWorld_ = 1; // |target - eye| of the start pose, kept for the target
    float fovYDegrees_ = 45;
    float speed_ = 20;
};

} // namespace conifer::viewer
