#include "viewer/input_script.hpp"

#include "core/error.hpp"
#include "scene/json_reader.hpp"

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

namespace conifer::viewer {

int InputScript::totalFrames() const {
    int n = 0;
    for (const ScriptStep& s : steps) n += s.frames;
    return n;
}

const ScriptStep* InputScript::stepAt(int frame, bool& first) const {
    for (const ScriptStep& s : steps) {
        if (frame < s.frames) {
            first = frame == 0;
            return &s;
        }
        frame -= s.frames;
    }
    return nullptr;
}

namespace {
std::vector<std::string> stringList(const scene::JsonReader& r, const std::string& key) {
    std::vector<std::string> out;
    if (!r.has(key)) return out;
    const nlohmann::json& v = r.raw(key);
    if (!v.is_array()) r.fail(key, std::string("expected an array of key names, got ") + v.type_name());
    for (std::size_t i = 0; i < v.size(); ++i) {
        if (!v[i].is_string()) r.fail(key + "[" + std::to_string(i) + "]", "expected a key name (string)");
        out.push_back(v[i].get<std::string>());
    }
    return out;
}
} // namespace

InputScript parseInputScript(const std::string& text, const std::string& fileName) {
    const nlohmann::json root = scene::parseJsonText(text, fileName);
    const scene::JsonReader r(root, fileName, "");
    if (r.string("format", "") != "conifer-view-script") r.fail("format", "expected \"conifer-view-script\"");
    if (r.integer("version", 0, 0, 1000) != 1) r.fail("version", "only version 1 is known");
    InputScript script;
    const std::vector<scene::JsonReader> steps = r.array("steps");
    if (steps.empty()) r.fail("steps", "missing or empty: a script needs at least one step");
    long long total = 0;
    for (const scene::JsonReader& s : steps) {
        ScriptStep step;
        step.frames = s.integer("frames", 1, 1, 1000000);
        total += step.frames;
        for (std::size_t i = 0; const std::string& k : stringList(s, "hold")) {
            FlyInput& in = step.input;
            if (k == "W") in.forward = true;
            else if (k == "S") in.back = true;
            else if (k == "A") in.left = true;
            else if (k == "D") in.right = true;
            else if (k == "E" || k == "Space") in.up = true;
            else if (k == "Q" || k == "Ctrl") in.down = true;
            else if (k == "Shift") in.fast = true;
            else s.fail("hold[" + std::to_string(i) + "]", "unknown held key '" + k + "' (W A S D Q E Space Ctrl Shift)");
            ++i;
        }
        if (s.has("look")) {
            const nlohmann::json& v = s.raw("look");
            if (!v.is_array() || v.size() != 2 || !v[0].is_number() || !v[1].is_number())
                s.fail("look", "expected [dx, dy], cursor pixels per frame");
            step.input.looking = true;
            step.input.lookDeltaPixels = {v[0].get<float>(), v[1].get<float>()};
            if (!std::isfinite(step.input.lookDeltaPixels.x) || !std::isfinite(step.input.lookDeltaPixels.y) ||
                std::abs(step.input.lookDeltaPixels.x) > 1e4 || std::abs(step.input.lookDeltaPixels.y) > 1e4)
                s.fail("look", "must be finite, at most 10000 pixels a frame");
        }
        step.input.scrollSteps = s.number("scroll", 0, -100, 100);
        step.press = stringList(s, "press");
        for (std::size_t i = 0; i < step.press.size(); ++i) {
            const std::string& k = step.press[i];
            if (k != "P" && k != "F1" && k != "F12" && k != "Home" && k != "R" && k != "C" && k != "Escape")
                s.fail("press[" + std::to_string(i) + "]", "unknown key '" + k + "' (P F1 F12 Home R C Escape)");
        }
        if (s.has("rebuild")) {
            const scene::JsonReader b = s.object("rebuild");
            step.rebuild = true;
            step.rebuildTrees = b.integer("trees", -1, 0, 2147483647);
            step.rebuildSeed = b.integer("seed", -1, 0, 2147483647);
            b.done();
        }
        s.done();
        script.steps.push_back(step);
    }
    if (total > 10000000) r.fail("steps", "more than 10 million frames in all");
    r.done();
    return script;
}

InputScript loadInputScript(const std::filesystem::path& file) {
    std::ifstream in(file, std::ios::binary);
    if (!in) throw InputError(file.string(), "cannot open the input script");
    std::ostringstream s;
    s << in.rdbuf();
    return parseInputScript(s.str(), file.string());
}

} // namespace conifer::viewer
