#pragma once
// Errors a user can cause. Each carries where it happened (file, then a key path or a
// line:column) and why, and maps to one exit code; main() catches them once.
#include <stdexcept>
#include <string>

namespace conifer {

enum class ExitCode : int {
    Ok = 0,
    CheckFailed = 1, // e.g. an image diff over its threshold
    BadInput = 2,    // bad scene, grammar, option or file
    NoGl = 3,        // no usable OpenGL context or display
};

// Bad input: a scene, grammar, option or file the user gave. Exit code 2.
class InputError : public std::runtime_error {
public:
    // `where` is e.g. "scenes/a.json: camera.fov" or "pine.lsys:12:5"; may be empty.
    InputError(std::string where, std::string reason);
    const std::string& where() const noexcept { return where_; }
    const std::string& reason() const noexcept { return reason_; }

private:
    std::string where_;
    std::string reason_;
};

// No usable GL context, backend or display. Exit code 3.
class GlUnavailable : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

// A check that ran and failed (image diff over threshold). Exit code 1.
class CheckFailed : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

} // namespace conifer
