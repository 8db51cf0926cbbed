// `conifer info`: the GL vendor/renderer/version of each backend that works here, and why
// the others don't, as JSON. `conifer info IMAGE...`: each image's size, channels and
// metadata, as JSON (what the tests read instead of OpenImageIO's command-line tools).
#include "app/cli_util.hpp"
#include "image/image_file.hpp"
#include "platform/gl_context.hpp"
#include "platform/window.hpp"

#include <iostream>
#include <memory>
#include <vector>
#include <nlohmann/json.hpp>

namespace conifer::app {

namespace {

nlohmann::json imageInfoJson(const std::string& path) {
    const image::ImageInfo info = image::readImageInfo(path);
    return {{"file", path},          {"format", info.format},
            {"width", info.width},   {"height", info.height},
            {"channels", info.channelNames}, {"pixel_type", info.pixelType},
            {"metadata", info.metadata}};
}

} // namespace

void addInfoCommand(CLI::App& app, Action& action) {
    CLI::App* cmd = app.add_subcommand(
        "info", "Print the OpenGL backends that work here, or with IMAGE files each image's size, channels and "
                "metadata, as JSON");
    auto images = std::make_shared<std::vector<std::string>>();
    cmd->add_option("images", *images, "Image files (PNG, EXR, ...) to describe instead of the backends");
    cmd->callback([&action, images] {
        if (!images->empty()) {
            action = [images] {
                nlohmann::json out = nlohmann::json::array();
                for (const std::string& path : *images) out.push_back(imageInfoJson(path));
                std::cout << (images->size() == 1 ? out[0] : out).dump(2) << "\n";
                return 0;
            };
            return;
        }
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
