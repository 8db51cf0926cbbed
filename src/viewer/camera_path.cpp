#include "viewer/camera_path.hpp"

#include "core/error.hpp"
#include "scene/json_reader.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>
#include <sstream>

namespace conifer::viewer {

namespace fs = std::filesystem;

CameraPose CameraPath::sample(double t) const {
    const auto& k = keyframes;
    if (!(t > k.front().timeSeconds)) return k.front().pose; // also NaN
    if (t >= k.back().timeSeconds) return k.back().pose;
    // First keyframe later than t; t lies in [a, b).
    const auto it = std::upper_bound(k.begin(), k.end(), t,
                                     [](double x, const Keyframe& f) { return x < f.timeSeconds; });
    const Keyframe& a = *(it - 1);
    const Keyframe& b = *it;
    if (t == a.timeSeconds) return a.pose;
    const float u = static_cast<float>((t - a.timeSeconds) / (b.timeSeconds - a.timeSeconds));
    const glm::vec3 da = a.pose.target - a.pose.eye, db = b.pose.target - b.pose.eye;
    const float la = glm::length(da), lb = glm::length(db);
    glm::vec3 dir = glm::mix(da / la, db / lb, u);
    // Opposite directions have no nlerp: keep a's until b takes over.
    dir = glm::length(dir) > 1e-6f ? glm::normalize(dir) : (u < 0.5f ? da / la : db / lb);
    CameraPose p;
    p.eye = glm::mix(a.pose.eye, b.pose.eye, u);
    p.target = p.eye + dir * glm::mix(la, lb, u);
    p.fovYDegrees = glm::mix(a.pose.fovYDegrees, b.pose.fovYDegrees, u);
    return p;
}

CameraPath parseCameraPath(const std::string& text, const std::string& fileName) {
    const nlohmann::json root = scene::parseJsonText(text, fileName);
    const scene::JsonReader r(root, fileName, "");
    if (r.string("format", "") != "conifer-camera-path")
        r.fail("format", "expected \"conifer-camera-path\" (is this a camera path file?)");
    if (r.integer("version", 0, 0, 1000) != 1) r.fail("version", "only version 1 is known");
    CameraPath path;
    path.scene = r.string("scene", "");
    if (!r.has("keyframes")) r.fail("keyframes", "missing: a path needs at least one keyframe");
    const std::vector<scene::JsonReader> frames = r.array("keyframes");
    if (frames.empty()) r.fail("keyframes", "empty: a path needs at least one keyframe");
    constexpr double kBig = 1e7; // metres; beyond any terrain, keeps float precision sane
    for (std::size_t i = 0; i < frames.size(); ++i) {
        const scene::JsonReader& f = frames[i];
        for (const char* key : {"t", "eye", "target"})
            if (!f.has(key)) f.fail(key, "missing");
        Keyframe k;
        k.timeSeconds = f.number("t", 0, 0, 1e7);
        k.pose.eye = f.vec3("eye", {}, -kBig, kBig);
        k.pose.target = f.vec3("target", {}, -kBig, kBig);
        k.pose.fovYDegrees = static_cast<float>(f.number("fov", 45, 1, 170));
        f.done();
        if (glm::length(k.pose.target - k.pose.eye) <= 0) f.fail("target", "must differ from eye");
        if (i > 0 && !(k.timeSeconds > path.keyframes.back().timeSeconds))
            f.fail("t", "times must increase strictly, got " + std::to_string(k.timeSeconds) + " after " +
                            std::to_string(path.keyframes.back().timeSeconds));
        path.keyframes.push_back(k);
    }
    r.done();
    return path;
}

CameraPath loadCameraPath(const fs::path& file) {
    std::ifstream in(file, std::ios::binary);
    if (!in) throw InputError(file.string(), "cannot open the camera path file");
    std::ostringstream s;
    s << in.rdbuf();
    return parseCameraPath(s.str(), file.string());
}

std::string cameraPathJson(const CameraPath& path) {
    nlohmann::json frames = nlohmann::json::array();
    auto v3 = [](glm::vec3 v) { return nlohmann::json::array({v.x, v.y, v.z}); };
    for (const Keyframe& k : path.keyframes)
        frames.push_back({{"t", k.timeSeconds}, {"eye", v3(k.pose.eye)}, {"target", v3(k.pose.target)},
                          {"fov", k.pose.fovYDegrees}});
    // One keyframe a line: diffable, and still small.
    std::ostringstream s;
    s << "{\n  \"format\": \"conifer-camera-path\",\n  \"version\": 1,\n  \"scene\": "
      << nlohmann::json(path.scene).dump() << ",\n  \"keyframes\": [\n";
    for (std::size_t i = 0; i < frames.size(); ++i)
        s << "    " << frames[i].dump() << (i + 1 < frames.size() ? ",\n" : "\n");
    s << "  ]\n}\n";
    return s.str();
}

void saveCameraPath(const fs::path& file, const CameraPath& path) {
    const fs::path tmp = file.string() + ".tmp";
    {
        std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
        if (!out) throw InputError(file.string(), "cannot write the camera path (directory missing or not writable?)");
        out << cameraPathJson(path);
        if (!out.flush()) throw InputError(file.string(), "writing the camera path failed");
    }
    std::error_code ec;
    fs::rename(tmp, file, ec);
    if (ec) throw InputError(file.string(), "cannot move the camera path into place: " + ec.message());
}

void PathRecorder::start(double now, std::string scene) {
    recording_ = true;
    start_ = now;
    path_ = CameraPath{std::move(scene), {}};
}

void PathRecorder::add(double now, const CameraPose& pose) {
    if (!recording_) return;
    const double t = std::max(0.0, now - start_);
    // A relative slack, so that frames at exactly the interval (60 fps recorded at 30 Hz)
    // are not lost to rounding.
    if (!path_.keyframes.empty() && t - path_.keyframes.back().timeSeconds < minInterval_ * (1 - 1e-6)) return;
    path_.keyframes.push_back({t, pose});
}

CameraPath PathRecorder::stop(double now, const CameraPose& pose) {
    const double t = std::max(0.0, now - start_);
    if (path_.keyframes.empty() || t > path_.keyframes.back().timeSeconds) path_.keyframes.push_back({t, pose});
    recording_ = false;
    return std::move(path_);
}

} // namespace conifer::viewer
