// `conifer diff A B`: compares two images in linear values, prints JSON, writes a heat map,
// and exits 0 (pass) or 1 (fail) like OpenImageIO's idiff.
#include "app/cli_util.hpp"
#include "image/image_diff.hpp"

#include <cmath>
#include <iostream>
#include <nlohmann/json.hpp>

namespace conifer::app {

namespace {
struct DiffOptions {
    std::string a, b, heatMap;
    float fail = 1e-6f, failPercent = 0, hardFail = 1e30f;
};

int runDiff(const DiffOptions& o) {
    const image::LinearImage a = image::readImage(o.a);
    const image::LinearImage b = image::readImage(o.b);
    const image::DiffThresholds t{o.fail, o.failPercent, o.hardFail};
    const image::DiffResult r = image::diffImages(a, b, t, o.a, o.b);
    if (!o.heatMap.empty()) {
        const float scale = r.maxAbs > 0 ? static_cast<float>(r.maxAbs) : 1.0f;
        image::writeImage(o.heatMap, image::diffHeatMap(a, b, scale), {{"conifer:heat_scale", std::to_string(scale)}});
    }
    nlohmann::json j = {{"a", o.a}, {"b", o.b}, {"width", r.width}, {"height", r.height},
                        {"rmse", r.rmse}, {"psnr_db", std::isinf(r.psnrDb) ? nlohmann::json("inf") : nlohmann::json(r.psnrDb)},
                        {"max_abs", r.maxAbs}, {"mean_abs", r.meanAbs}, {"alpha_rmse", r.alphaRmse},
                        {"fail_threshold", o.fail}, {"fail_fraction", r.failFraction},
                        {"ssim", r.ssim}, {"passed", r.passed}};
    if (!o.heatMap.empty()) j["heat_map"] = o.heatMap;
    std::cout << j.dump(2) << "\n";
    return r.passed ? 0 : static_cast<int>(ExitCode::CheckFailed);
}
} // namespace

void addDiffCommand(CLI::App& app, Action& action) {
    auto o = std::make_shared<DiffOptions>();
    CLI::App* cmd = app.add_subcommand("diff", "Compare two images (linear RMSE, PSNR, SSIM); exit 1 over threshold");
    cmd->add_option("a", o->a, "First image")->required();
    cmd->add_option("b", o->b, "Second image")->required();
    cmd->add_option("-o,--output", o->heatMap, "Write a heat map of the difference (.png or .exr)");
    cmd->add_option("--fail", o->fail, "A pixel fails when a channel differs by more (linear)")->capture_default_str();
    cmd->add_option("--fail-percent", o->failPercent, "Fail when more than this % of pixels fail")->capture_default_str();
    cmd->add_option("--hard-fail", o->hardFail, "Fail when any pixel differs by more than this");
    cmd->callback([&action, o] { action = [o] { return runDiff(*o); }; });
}

} // namespace conifer::app
