#pragma once
// Small helpers shared by the subcommands: option parsing with clear errors, JSON output.
#include "core/error.hpp"

#include <CLI/CLI.hpp>
#include <cmath>
#include <functional>
#include <glm/vec3.hpp>
#include <optional>
#include <string>

namespace conifer::app {

// The chosen subcommand's work; returns the exit code.
using Action = std::function<int()>;

// "x,y,z" -> vec3, finite; InputError naming the option otherwise.
glm::vec3 parseVec3(const std::string& option, const std::string& text);
// "WxH" -> {W, H} in 1..16384.
std::pair<int, int> parseSize(const std::string& option, const std::string& text);

// Progress bar on stderr when it is a terminal and the work has lasted over a second.
class ProgressBar {
public:
    explicit ProgressBar(std::string label);
    ~ProgressBar();
    void update(int done, int total);

private:
    std::string label_;
    double start_;
    bool shown_ = false;
    bool terminal_;
};

void addInfoCommand(CLI::App& app, Action& action);
void addRenderCommand(CLI::App& app, Action& action);
void addDiffCommand(CLI::App& app, Action& action);
void addViewCommand(CLI::App& app, Action& action);
void addLsystemCommand(CLI::App& app, Action& action);
void addProbeCommand(CLI::App& app, Action& action);
void addBenchCommand(CLI::App& app, Action& action);

} // namespace conifer::app
