#include "bench/report_plots.hpp"

#include "core/error.hpp"

#include <nlohmann/json.hpp>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <fstream>
#include <spawn.h>
#include <sstream>
#include <sys/wait.h>
#include <unistd.h>

extern char** environ;

namespace conifer::bench {

namespace {

constexpr const char* kPackage = "python3-matplotlib";

std::string fileText(const std::filesystem::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

// Runs argv (searched on PATH) with stdout and stderr into `log`; the exit status, or -1
// with `spawnError` set when it could not start.
int runLogged(const std::vector<std::string>& args, const std::filesystem::path& log,
              int& spawnError) {
    std::vector<char*> argv;
    for (const std::string& a : args)
        argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log.c_str(),
                                     O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
    pid_t pid = 0;
    spawnError = posix_spawnp(&pid, argv[0], &actions, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    if (spawnError != 0)
        return -1;
    int status = 0;
    while (waitpid(pid, &status, 0) < 0)
        if (errno != EINTR)
            return -1;
    return WIFEXITED(status) ? WEXITSTATUS(status)
                             : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
}

} // namespace

std::string plotPython() {
    const char* p = std::getenv("CONIFER_PYTHON");
    if (p && *p)
        return p;
    // The interpreter Debian's python3-matplotlib installs for; a python3 earlier on PATH (a
    // pyenv or venv one) may not have it.
    std::error_code ec;
    if (std::filesystem::exists("/usr/bin/python3", ec))
        return "/usr/bin/python3";
    return "python3";
}

std::filesystem::path plotScript() {
    const char* p = std::getenv("CONIFER_BENCH_PLOT_SCRIPT");
    return p && *p ? std::filesystem::path(p) : std::filesystem::path(CONIFER_BENCH_PLOT_SCRIPT);
}

std::vector<std::filesystem::path> writeBenchPlots(const std::filesystem::path& dir,
                                                   const std::filesystem::path& resultsCsv) {
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec)
        throw InputError(dir.string(), "cannot create the plot folder: " + ec.message());
    const std::filesystem::path script = plotScript();
    if (!std::filesystem::is_regular_file(script, ec))
        throw CheckFailed("plot step: " + script.string() +
                          " not found (set CONIFER_BENCH_PLOT_SCRIPT to src/bench/bench_plots.py)");
    const std::filesystem::path log = dir / "plots.log";
    const std::filesystem::path manifest = dir / "plots.json";
    std::filesystem::remove(manifest, ec);
    const std::string python = plotPython();
    int spawnError = 0;
    const int rc =
        runLogged({python, script.string(), resultsCsv.string(), dir.string()}, log, spawnError);
    std::string output = fileText(log);
    while (!output.empty() && (output.back() == '\n' || output.back() == '\r'))
        output.pop_back();
    if (rc == -1)
        throw CheckFailed("plot step: cannot run '" + python + "' (" + std::strerror(spawnError) +
                          "): the plots need Python 3 with matplotlib, Debian package " + kPackage +
                          " (results.json, .csv and .md are written; --no-plots skips this step)");
    if (rc == 3)
        throw CheckFailed("plot step: " + output + " (results.json, .csv and .md are written)");
    if (rc != 0)
        throw CheckFailed("plot step: " + python + " " + script.string() + " exited with " +
                          std::to_string(rc) + ": " + output);
    std::vector<std::filesystem::path> written;
    try {
        const nlohmann::json j = nlohmann::json::parse(fileText(manifest));
        for (const auto& p : j.at("plots"))
            written.push_back(dir / p.at("file").get<std::string>());
    } catch (const nlohmann::json::exception& e) {
        throw CheckFailed("plot step: " + manifest.string() + ": " + e.what());
    }
    return written;
}

} // namespace conifer::bench
