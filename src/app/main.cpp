// conifer: one executable, several subcommands. Errors are caught once, here, and turned
// into exit codes (core/error.hpp).
#include <CLI/CLI.hpp>
#include <cstdio>

int main(int argc, char** argv) {
    CLI::App app{"conifer: real-time rendering of conifer forests with analytic LOD shaders"};
    app.require_subcommand(1);
    CLI11_PARSE(app, argc, argv);
    return 0;
}
