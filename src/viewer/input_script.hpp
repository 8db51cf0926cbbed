#pragma once
// Scripted input for `conifer view --script FILE`: what a person at the keyboard would do,
// frame by frame, so that the window can be driven under Xvfb in tests and paths can be
// recorded reproducibly. JSON, read strictly:
//   {"format": "conifer-view-script", "version": 1, "steps": [
//     {"frames": 10, "hold": ["W", "Shift"], "look": [4, 0], "scroll": 0, "press": ["P"]}, ...]}
// hold: keys held for the whole step (W A S D Q E Space Ctrl Shift); look: cursor pixels per
// frame with the look button down; scroll: wheel notches on the step's first frame; press:
// keys pressed once on the step's first frame (P F1 F12 Home R C Escape); rebuild: on the
// step's first frame, what the panel's "rebuild forest" button does, with {"trees": N,
// "seed": S} (either may be left out: the current value).
#include "viewer/fly_camera.hpp"

#include <filesystem>
#include <string>
#include <vector>

namespace conifer::viewer {

struct ScriptStep {
    int frames = 1;
    FlyInput input;                 // held keys and look; scrollSteps for the first frame
    std::vector<std::string> press; // key names, as listed above
    bool rebuild = false;           // the panel's "rebuild forest"
    int rebuildTrees = -1;          // -1: keep
    long long rebuildSeed = -1;     // -1: keep
};

struct InputScript {
    std::vector<ScriptStep> steps;
    int totalFrames() const;
    // Step at frame `frame` (0-based) and whether it is that step's first frame; nullptr
    // past the end.
    const ScriptStep* stepAt(int frame, bool& firstFrameOfStep) const;
};

InputScript parseInputScript(const std::string& jsonText, const std::string& fileName);
InputScript loadInputScript(const std::filesystem::path& file);

} // namespace conifer::viewer
