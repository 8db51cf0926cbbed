// conifer: one executable, several subcommands. Errors a user can cause are caught once,
// here, and turned into exit codes: 0 ok, 1 a failed check, 2 bad input or usage, 3 no
// usable GL (core/error.hpp).
#include "app/cli_util.hpp"
#include "core/error.hpp"
#include "gl/shader_library.hpp"

#include <cstdio>

int main(int argc, char** argv) {
    using namespace conifer;
    CLI::App app{"conifer: real-time rendering of conifer forests with analytic, hierarchical "
                 "level-of-detail shaders"};
    app.require_subcommand(1);
    app.set_version_flag("--version", "conifer 0.1.0");
    app::Action action;
    app::addInfoCommand(app, action);
    app::addRenderCommand(app, action);
    app::addDiffCommand(app, action);
    app::addViewCommand(app, action);
    app::addLsystemCommand(app, action);
    app::addProbeCommand(app, action);
    app::addBenchCommand(app, action);
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        const int code = app.exit(e);
        return code == 0 ? 0 : static_cast<int>(ExitCode::BadInput);
    }
    try {
        return action ? action() : 0;
    } catch (const InputError& e) {
        std::fprintf(stderr, "conifer: error: %s\n", e.what());
        return static_cast<int>(ExitCode::BadInput);
    } catch (const GlUnavailable& e) {
        std::fprintf(stderr, "conifer: no usable OpenGL: %s\n", e.what());
        return static_cast<int>(ExitCode::NoGl);
    } catch (const gl::ShaderError& e) {
        std::fprintf(stderr, "conifer: shader error: %s\n", e.what());
        return static_cast<int>(ExitCode::NoGl);
    } catch (const CheckFailed& e) {
        std::fprintf(stderr, "conifer: check failed: %s\n", e.what());
        return static_cast<int>(ExitCode::CheckFailed);
    } catch (const std::bad_alloc&) {
        std::fprintf(stderr, "conifer: error: out of memory\n");
        return static_cast<int>(ExitCode::BadInput);
    }
}
