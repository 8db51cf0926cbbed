// CPU only: the fly camera controller, camera paths and frame-time statistics.
#include "core/error.hpp"
#include "viewer/camera_path.hpp"
#include "viewer/fly_camera.hpp"
#include "viewer/frame_time_history.hpp"
#include "viewer/input_script.hpp"

#include <cmath>
#include <filesystem>
#include <glm/geometric.hpp>
#include <gtest/gtest.h>

using namespace conifer;
using namespace conifer::viewer;

namespace {
const CameraPose kStart{{0, 10, 0}, {0, 10, -5}, 45}; // looking along -Z, level
constexpr float kPi = 3.14159265358979f;

float distance(glm::vec3 a, glm::vec3 b) { return glm::length(a - b); }
} // namespace

TEST(FlyCamera, StartPoseIsKept) {
    FlyCamera c(kStart);
    const CameraPose p = c.pose();
    EXPECT_FLOAT_EQ(p.eye.y, 10);
    EXPECT_NEAR(distance(p.target, kStart.target), 0, 1e-5);
    EXPECT_FLOAT_EQ(p.fovYDegrees, 45);
}

namespace {
// Holds `in` for `seconds` in steps of 0.1 s (under maxStepSeconds).
void hold(FlyCamera& c, const FlyInput& in, float seconds) {
    for (int i = 0; i < static_cast<int>(std::lround(seconds / 0.1f)); ++i) c.update(in, 0.1f);
}
} // namespace

TEST(FlyCamera, KeysMoveAlongViewAxes) {
    FlyInput w;
    w.forward = true;
    FlyCamera c(kStart, 10);
    hold(c, w, 0.5f); // 10 m/s for 0.5 s along -Z
    EXPECT_NEAR(c.eye().x, 0, 1e-5);
    EXPECT_NEAR(c.eye().z, -5, 1e-5);

    FlyInput d;
    d.right = true;
    FlyCamera r(kStart, 10);
    hold(r, d, 0.5f); // right of -Z is +X
    EXPECT_NEAR(r.eye().x, 5, 1e-5);
    EXPECT_NEAR(r.eye().z, 0, 1e-5);

    FlyInput up;
    up.up = true;
    up.fast = true;
    FlyCamera u(kStart, 10);
    hold(u, up, 0.5f); // Shift: x4
    EXPECT_NEAR(u.eye().y, 10 + 20, 1e-4);

    FlyInput diagonal; // W+D is not faster than W
    diagonal.forward = diagonal.right = true;
    FlyCamera g(kStart, 10);
    hold(g, diagonal, 1.0f);
    EXPECT_NEAR(distance(g.eye(), kStart.eye), 10, 1e-4);

    FlyInput opposite; // W+S cancel
    opposite.forward = opposite.back = true;
    FlyCamera o(kStart, 10);
    hold(o, opposite, 1.0f);
    EXPECT_EQ(o.eye(), kStart.eye);
}

TEST(FlyCamera, MouseLooksOnlyWhileLooking) {
    FlyInput drag;
    drag.lookDeltaPixels = {100, 0};
    FlyCamera c(kStart);
    c.update(drag, 0.016f);
    EXPECT_FLOAT_EQ(c.yawRadians(), 0); // not looking: the cursor moves freely
    drag.looking = true;
    c.update(drag, 0.016f);
    EXPECT_NEAR(c.yawRadians(), 100 * c.settings().lookRadiansPerPixel, 1e-6);
    EXPECT_GT(c.forward().x, 0); // dragging right turns right
    FlyInput down;
    down.looking = true;
    down.lookDeltaPixels = {0, 50};
    c.update(down, 0.016f);
    EXPECT_LT(c.forward().y, 0); // dragging down looks down
}

TEST(FlyCamera, PitchIsClampedShortOfVertical) {
    FlyInput look;
    look.looking = true;
    look.lookDeltaPixels = {0, -100000}; // far more than 90 degrees up
    FlyCamera c(kStart);
    c.update(look, 0.016f);
    EXPECT_FLOAT_EQ(c.pitchRadians(), c.settings().pitchLimitRadians);
    EXPECT_LT(c.pitchRadians(), kPi / 2);
    // The view direction stays well defined: target - eye is not parallel to Y.
    const glm::vec3 f = c.forward();
    EXPECT_GT(std::hypot(f.x, f.z), 0.01f);
    look.lookDeltaPixels = {0, 200000};
    c.update(look, 0.016f);
    EXPECT_FLOAT_EQ(c.pitchRadians(), -c.settings().pitchLimitRadians);
    // A start pose looking straight down is clamped too.
    FlyCamera s(CameraPose{{0, 10, 0}, {0, 0, 0}, 45});
    EXPECT_FLOAT_EQ(s.pitchRadians(), -s.settings().pitchLimitRadians);
}

TEST(FlyCamera, ScrollSetsSpeedOnAnExponentialScale) {
    FlyCamera c(kStart, 10);
    FlyInput in;
    in.scrollSteps = 2;
    c.update(in, 0.016f);
    EXPECT_NEAR(c.speedWorldPerSecond(), 10 * 1.25f * 1.25f, 1e-4);
    in.scrollSteps = -4;
    c.update(in, 0.016f);
    EXPECT_NEAR(c.speedWorldPerSecond(), 10 / (1.25f * 1.25f), 1e-4);
    in.scrollSteps = 1000; // clamped, finite
    c.update(in, 0.016f);
    EXPECT_FLOAT_EQ(c.speedWorldPerSecond(), c.settings().maxSpeedWorld);
    in.scrollSteps = -1000;
    c.update(in, 0.016f);
    EXPECT_FLOAT_EQ(c.speedWorldPerSecond(), c.settings().minSpeedWorld);
}

TEST(FlyCamera, DistanceIsIndependentOfFrameRate) {
    // One second of W+D+Q at 30 fps and at 120 fps ends at the same point.
    FlyInput in;
    in.forward = in.right = in.up = true;
    FlyCamera at30(kStart, 7), at120(kStart, 7);
    for (int i = 0; i < 30; ++i) at30.update(in, 1.0f / 30);
    for (int i = 0; i < 120; ++i) at120.update(in, 1.0f / 120);
    EXPECT_NEAR(distance(at30.eye(), kStart.eye), 7, 1e-4);
    EXPECT_LT(distance(at30.eye(), at120.eye()), 1e-4);
    // While looking around too: the path differs, but 30 and 120 fps agree when the mouse
    // moves the same total amount.
    FlyCamera a(kStart, 7), b(kStart, 7);
    FlyInput turnA = in, turnB = in;
    turnA.looking = turnB.looking = true;
    turnA.lookDeltaPixels = {8, 0};
    turnB.lookDeltaPixels = {2, 0};
    for (int i = 0; i < 30; ++i) a.update(turnA, 1.0f / 30);
    for (int i = 0; i < 120; ++i) b.update(turnB, 1.0f / 120);
    EXPECT_NEAR(a.yawRadians(), b.yawRadians(), 1e-5);
    // Both are polylines of the same arc, first order in the step h (each step moves along
    // the direction at its end). Closed form of the arc: horizontal speed vh = 7 sqrt(2/3)
    // turning at w = 0.72 rad/s; the polyline's end lies ~ h/2 vh |e^{iwT} - 1| from it.
    const float w = 240 * 0.003f, vh = 7 * std::sqrt(2.0f / 3.0f), T = 1;
    const float k = 7 / std::sqrt(3.0f) / w; // (f + right) / sqrt 3, integrated over yaw
    const glm::vec3 exact{k * ((1 - std::cos(w * T)) + std::sin(w * T)), 10 + 7 / std::sqrt(3.0f) * T,
                          k * ((1 - std::cos(w * T)) - std::sin(w * T))};
    const float chord = 2 * std::sin(w * T / 2); // |e^{iwT} - 1|
    EXPECT_NEAR(distance(a.eye(), exact), (1.0f / 30) / 2 * vh * chord, 0.005f);  // 0.067 m
    EXPECT_NEAR(distance(b.eye(), exact), (1.0f / 120) / 2 * vh * chord, 0.002f); // 0.017 m
    EXPECT_NEAR(a.eye().y, b.eye().y, 1e-4); // the vertical part is exact at any rate
}

TEST(FlyCamera, StallsAreClampedAndBadTimesIgnored) {
    FlyInput in;
    in.forward = true;
    FlyCamera c(kStart, 10);
    c.update(in, 5.0f); // a 5 s stall moves at most maxStepSeconds
    EXPECT_NEAR(distance(c.eye(), kStart.eye), 10 * c.settings().maxStepSeconds, 1e-4);
    const glm::vec3 before = c.eye();
    c.update(in, std::nanf(""));
    c.update(in, -1.0f);
    EXPECT_EQ(c.eye(), before);
}

TEST(FlyCamera, CannotGoBelowTheTerrain) {
    // A slope y = 0.5 x: flying down and along it keeps the eye 1.5 m above the surface.
    auto ground = [](float x, float) { return 0.5f * x; };
    FlyCamera c(CameraPose{{0, 3, 0}, {1, 3, 0}, 45}, 10, {}, ground);
    FlyInput down;
    down.down = true;
    for (int i = 0; i < 100; ++i) c.update(down, 0.05f);
    EXPECT_NEAR(c.eye().y, 0 + 1.5f, 1e-5);
    FlyInput along; // forward (+X, uphill) while pressing down
    along.forward = along.down = true;
    for (int i = 0; i < 20; ++i) c.update(along, 0.05f);
    EXPECT_GT(c.eye().x, 5);
    EXPECT_NEAR(c.eye().y, 0.5f * c.eye().x + 1.5f, 1e-4);
    // Above the surface, nothing is forced.
    FlyInput up;
    up.up = true;
    c.update(up, 0.1f);
    EXPECT_NEAR(c.eye().y, 0.5f * c.eye().x + 1.5f + 1.0f, 1e-4);
}

TEST(FlyCamera, HomeResetsPoseAndKeepsSpeed) {
    FlyCamera c(kStart, 10);
    FlyInput in;
    in.forward = in.looking = true;
    in.lookDeltaPixels = {300, 100};
    in.scrollSteps = 3;
    c.update(in, 0.2f);
    c.reset(kStart);
    EXPECT_EQ(c.eye(), kStart.eye);
    EXPECT_NEAR(distance(c.pose().target, kStart.target), 0, 1e-5);
    EXPECT_NEAR(c.speedWorldPerSecond(), 10 * std::pow(1.25f, 3.0f), 1e-3);
}

TEST(CameraPath, SampleInterpolatesAndHolds) {
    CameraPath p;
    p.keyframes = {{0, {{0, 0, 0}, {0, 0, -2}, 40}}, {2, {{10, 0, 0}, {10, 0, -4}, 60}}};
    EXPECT_EQ(p.sample(-1).eye, p.keyframes[0].pose.eye);
    EXPECT_EQ(p.sample(0).target, p.keyframes[0].pose.target);
    EXPECT_EQ(p.sample(2).target, p.keyframes[1].pose.target);
    EXPECT_EQ(p.sample(99).eye, p.keyframes[1].pose.eye);
    const CameraPose mid = p.sample(1);
    EXPECT_NEAR(mid.eye.x, 5, 1e-5);
    EXPECT_NEAR(mid.fovYDegrees, 50, 1e-5);
    EXPECT_NEAR(distance(mid.target, {5, 0, -3}), 0, 1e-5); // same direction, distance 3
    // A turn of 90 degrees: at the midpoint the view looks half way, unit direction.
    CameraPath turn;
    turn.keyframes = {{0, {{0, 0, 0}, {0, 0, -1}, 45}}, {1, {{0, 0, 0}, {1, 0, 0}, 45}}};
    const glm::vec3 d = turn.sample(0.5).target;
    EXPECT_NEAR(d.x, std::sqrt(0.5f), 1e-5);
    EXPECT_NEAR(d.z, -std::sqrt(0.5f), 1e-5);
}

TEST(CameraPath, RecordSaveLoadRoundTrip) {
    // Fly a scripted second at 60 fps, recording at 30 Hz; the file reloads to the same
    // keyframes, bit for bit (floats are written with round-trip precision).
    FlyCamera c(kStart, 10);
    PathRecorder rec(1.0 / 30);
    rec.start(100.0, "assets/scenes/default.json");
    FlyInput in;
    in.forward = in.looking = true;
    in.lookDeltaPixels = {3, 1};
    double now = 100.0;
    for (int i = 0; i < 60; ++i) {
        c.update(in, 1.0f / 60);
        now += 1.0 / 60;
        rec.add(now, c.pose());
    }
    const CameraPath recorded = rec.stop(now + 0.01, c.pose());
    EXPECT_FALSE(rec.recording());
    EXPECT_GE(recorded.keyframes.size(), 29u);
    EXPECT_LE(recorded.keyframes.size(), 32u);
    EXPECT_NEAR(recorded.durationSeconds(), 1.01, 1e-9);
    EXPECT_EQ(recorded.sample(1e9).eye, c.pose().eye); // ends where flying ended

    const auto file = std::filesystem::temp_directory_path() / "conifer_test_path_roundtrip.json";
    saveCameraPath(file, recorded);
    const CameraPath loaded = loadCameraPath(file);
    std::filesystem::remove(file);
    EXPECT_EQ(loaded.scene, "assets/scenes/default.json");
    ASSERT_EQ(loaded.keyframes.size(), recorded.keyframes.size());
    for (std::size_t i = 0; i < loaded.keyframes.size(); ++i) {
        EXPECT_EQ(loaded.keyframes[i].timeSeconds, recorded.keyframes[i].timeSeconds);
        EXPECT_EQ(loaded.keyframes[i].pose.eye, recorded.keyframes[i].pose.eye);
        EXPECT_EQ(loaded.keyframes[i].pose.target, recorded.keyframes[i].pose.target);
        EXPECT_EQ(loaded.keyframes[i].pose.fovYDegrees, recorded.keyframes[i].pose.fovYDegrees);
    }
}

namespace {
std::string errorOf(const std::string& json) {
    try {
        parseCameraPath(json, "p.json");
    } catch (const InputError& e) {
        return e.what();
    }
    return "";
}
} // namespace

TEST(CameraPath, BadFilesNameTheKey) {
    const std::string head = R"({"format":"conifer-camera-path","version":1,"keyframes":)";
    EXPECT_NE(errorOf("{").find("p.json"), std::string::npos);
    EXPECT_NE(errorOf("{").find("invalid JSON"), std::string::npos);
    EXPECT_NE(errorOf(R"({"version":1,"keyframes":[]})").find("format"), std::string::npos);
    EXPECT_NE(errorOf(head + "[]}").find("keyframes"), std::string::npos);
    EXPECT_NE(errorOf(head + R"([{"t":0,"eye":[0,0,0]}]})").find("keyframes[0].target"), std::string::npos);
    EXPECT_NE(errorOf(head + R"([{"t":0,"eye":[0,0,0],"target":[0,0,0]}]})").find("must differ"), std::string::npos);
    EXPECT_NE(errorOf(head + R"([{"t":0,"eye":[0,0,0],"target":[1,0,0],"fov":500}]})").find("keyframes[0].fov"),
              std::string::npos);
    EXPECT_NE(errorOf(head + R"([{"t":1,"eye":[0,0,0],"target":[1,0,0]},{"t":1,"eye":[0,0,0],"target":[1,0,0]}]})")
                  .find("keyframes[1].t"),
              std::string::npos);
    EXPECT_NE(errorOf(head + R"([{"t":0,"eye":[0,0,0],"target":[1,0,0],"zoom":2}]})").find("keyframes[0].zoom"),
              std::string::npos);
    EXPECT_NE(errorOf(head + R"([{"t":0,"eye":[0,"a",0],"target":[1,0,0]}]})").find("keyframes[0].eye[1]"),
              std::string::npos);
    EXPECT_EQ(errorOf(head + R"([{"t":0,"eye":[0,0,0],"target":[1,0,0]}]})"), "");
    EXPECT_THROW(loadCameraPath("/nonexistent/dir/p.json"), InputError);
    EXPECT_THROW(saveCameraPath("/nonexistent/dir/p.json", CameraPath{"", {{0, kStart}}}), InputError);
}

TEST(FrameTimeHistory, PercentilesAndRingOrder) {
    FrameTimeHistory h(100);
    EXPECT_EQ(h.percentile(50), 0);
    for (int i = 100; i >= 1; --i) h.push(static_cast<float>(i)); // 100 .. 1
    EXPECT_EQ(h.percentile(50), 50);
    EXPECT_EQ(h.percentile(95), 95);
    EXPECT_EQ(h.percentile(100), 100);
    EXPECT_EQ(h.ordered().front(), 100);
    for (int i = 0; i < 10; ++i) h.push(1000); // overwrites the 10 oldest (100 .. 91)
    EXPECT_EQ(h.size(), 100u);
    EXPECT_EQ(h.ordered().front(), 90);
    EXPECT_EQ(h.ordered().back(), 1000);
    EXPECT_EQ(h.percentile(90), 90);
    EXPECT_EQ(h.percentile(91), 1000);
    h.push(-1); // "unavailable" GPU time: not a sample
    EXPECT_EQ(h.ordered().back(), 1000);
}

TEST(InputScript, StepsAndErrors) {
    const InputScript s = parseInputScript(
        R"({"format":"conifer-view-script","version":1,"steps":[
            {"frames":3,"hold":["W","Shift"],"press":["P"]},
            {"frames":2,"look":[4,-1],"scroll":2}]})",
        "s.json");
    EXPECT_EQ(s.totalFrames(), 5);
    bool first = false;
    const ScriptStep* a = s.stepAt(0, first);
    ASSERT_NE(a, nullptr);
    EXPECT_TRUE(first);
    EXPECT_TRUE(a->input.forward && a->input.fast && !a->input.looking);
    EXPECT_EQ(a->press, std::vector<std::string>{"P"});
    EXPECT_EQ(s.stepAt(2, first), a);
    EXPECT_FALSE(first);
    const ScriptStep* b = s.stepAt(3, first);
    ASSERT_NE(b, nullptr);
    EXPECT_TRUE(first && b->input.looking);
    EXPECT_EQ(b->input.lookDeltaPixels, glm::vec2(4, -1));
    EXPECT_EQ(b->input.scrollSteps, 2);
    EXPECT_EQ(s.stepAt(5, first), nullptr);

    auto err = [](const std::string& steps) {
        try {
            parseInputScript(R"({"format":"conifer-view-script","version":1,"steps":)" + steps + "}", "s.json");
        } catch (const InputError& e) {
            return std::string(e.what());
        }
        return std::string();
    };
    EXPECT_NE(err("[]").find("s.json: steps"), std::string::npos);
    EXPECT_NE(err(R"([{"frames":0}])").find("steps[0].frames"), std::string::npos);
    EXPECT_NE(err(R"([{"hold":["X"]}])").find("steps[0].hold[0]"), std::string::npos);
    EXPECT_NE(err(R"([{"press":["W"]}])").find("steps[0].press[0]"), std::string::npos);
    EXPECT_NE(err(R"([{"look":[1]}])").find("steps[0].look"), std::string::npos);
    EXPECT_NE(err(R"([{"jump":1}])").find("steps[0].jump"), std::string::npos);
    EXPECT_NE(err(R"([{"rebuild":{"tres":3}}])").find("steps[0].rebuild.tres"), std::string::npos);
    const InputScript r = parseInputScript(
        R"({"format":"conifer-view-script","version":1,"steps":[{"rebuild":{"trees":3}}]})", "r.json");
    EXPECT_TRUE(r.steps[0].rebuild);
    EXPECT_EQ(r.steps[0].rebuildTrees, 3);
    EXPECT_EQ(r.steps[0].rebuildSeed, -1);
    EXPECT_FALSE(s.steps[0].rebuild);
}
