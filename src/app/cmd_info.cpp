// `conifer info`: the GL vendor/renderer/version of each backend that works here, and why
// the others don't, as JSON.
#include "app/cli_util.hpp"
#include "platform/gl_context.hpp"
#include "platform/window.hpp"

#include <iostream>
#include <nlohmann/json.hpp>

namespace conifer::app {

void addInfoCommand(CLI::App& app, Action& action) {
    CLI::App* cmd = app.add_subcommand("info", "Print the OpenGL backends that work here, as JSON");
    cmd->callback([&action] {
        action = [] {
            nlohmann::json out;
            out["version"] = "0.1.0";
            for (platform::Backend b : {platform::Backend::Egl, platform::Backend::OsMesa}) {
                nlohmann::json entry;
                try {
                    auto context = platform::createHeadlessContext(b);
                    const auto& i = context->info();
                    entry = {{"available", true}, {"device", i.device}, {"vendor", i.vendor},
                             {"renderer", i.renderer}, {"version", i.version}, {"glsl", i.glslVersion}};
                } catch (const GlUnavailable& e) {
                    entry = {{"available", false}, {"why", e.what()}};
                }
                out["backends"][platform::backendName(b)] = entry;
            }
            const std::string why = platform::whyNoDisplay();
            out["window"] = why.empty() ? nlohmann::json{{"display", true}}
                                        : nlohmann::json{{"display", false}, {"why", why}};
            std::cout << out.dump(2) << "\n";
            return 0;
        };
    });
}

} // namespace conifer::app
