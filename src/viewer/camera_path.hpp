#pragma once
// Camera paths: timestamped keyframes (eye, target, vertical fov) recorded in `conifer view`
// (key P), replayed with `conifer view --play PATH`, rendered headless frame by frame.
//
// File format (JSON, read strictly like scene files: unknown keys and bad values are
// InputErrors naming the file and key path):
//   {"format": "conifer-camera-path", "version": 1, "scene": "assets/scenes/x.json",
//    "keyframes": [{"t": 0.0, "eye": [x,y,z], "target": [x,y,z], "fov": 45}, ...]}
// t in seconds from the start, strictly increasing; "scene" is informative only.
#include "viewer/fly_camera.hpp"

#include <filesystem>
#include <string>
#include <vector>

namespace conifer::viewer {

struct Keyframe {
    double timeSeconds = 0;
    CameraPose pose;
};

struct CameraPath {
    std::string scene; // the scene it was recorded over (informative)
    std::vector<Keyframe> keyframes;

    double durationSeconds() const { return keyframes.empty() ? 0.0 : keyframes.back().timeSeconds; }
    // The pose at time t: eye and fov linear between the two keyframes around t, the view
    // direction normalised-linear (nlerp) and the focus distance linear; held before the
    // first and after the last keyframe. At a keyframe's time, exactly that keyframe.
    // Precondition: at least one keyframe (parse and the recorder guarantee it).
    CameraPose sample(double timeSeconds) const;
};

CameraPath parseCameraPath(const std::string& jsonText, const std::string& fileName);
CameraPath loadCameraPath(const std::filesystem::path& file); // InputError if unreadable
std::string cameraPathJson(const CameraPath& path);
// Written to a temporary file and renamed into place; InputError naming the path on failure.
void saveCameraPath(const std::filesystem::path& file, const CameraPath& path);

// Records poses while the viewer flies: a keyframe at most every minIntervalSeconds (and
// always the first), times relative to start().
class PathRecorder {
public:
    explicit PathRecorder(double minIntervalSeconds = 1.0 / 30.0) : minInterval_(minIntervalSeconds) {}
    void start(double nowSeconds, std::string scene);
    void add(double nowSeconds, const CameraPose& pose);
    // Ends the recording; the path holds the last pose too (so replay ends where flying did).
    CameraPath stop(double nowSeconds, const CameraPose& pose);
    bool recording() const { return recording_; }
    std::size_t size() const { return path_.keyframes.size(); }

private:
    double minInterval_;
    double start_ = 0;
    bool recording_ = false;
    CameraPath path_;
};

} // namespace conifer::viewer
