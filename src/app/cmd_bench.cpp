// `conifer bench`: frame time against error for each scenario x level-of-detail policy, the
// scaling with trees, resolution and culling, written to results.json / .csv / .md and plots
// (src/bench/). --quick is the smoke subset that ctest runs.
#include "app/cli_util.hpp"
#include "bench/report_plots.hpp"
#include "bench/runner.hpp"

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <sstream>

namespace conifer::app {

namespace {

struct BenchOptions {
    bool quick = false;
    std::string out = "out/bench";
    std::string size;
    int frames = 0, warmup = -1, refSpp = 0, flythroughSamples = 6, flickerFrames = 6;
    std::string only;
    double maxLevel0Seconds = 600;
    std::string backend = "auto";
    bool noCache = false;
    bool noPlots = false;
    bool images = false;
    bool list = false;
};

std::string commandLine(const BenchOptions& o) {
    std::ostringstream c;
    c << "conifer bench" << (o.quick ? " --quick" : "") << " --out " << o.out;
    if (!o.size.empty()) c << " --size " << o.size;
    if (o.frames > 0) c << " --frames " << o.frames;
    if (o.warmup >= 0) c << " --warmup " << o.warmup;
    if (o.refSpp > 0) c << " --ref-spp " << o.refSpp;
    if (!o.only.empty()) c << " --only '" << o.only << "'";
    if (o.maxLevel0Seconds != 600) c << " --max-level0-seconds " << o.maxLevel0Seconds;
    if (!o.quick) c << " --flythrough-samples " << o.flythroughSamples << " --flicker-frames " << o.flickerFrames;
    if (o.noCache) c << " --no-cache";
    if (o.noPlots) c << " --no-plots";
    if (o.images) c << " --images";
    if (o.backend != "auto") c << " --backend " << o.backend;
    return c.str();
}

// "64 spp"; "4 spp (set by the scenarios)" where every scenario sets its own (the species group).
std::string referenceSppText(const bench::BenchResults& res) {
    std::vector<int> own;
    for (const bench::Record& r : res.records)
        if (r.referenceSpp != res.settings.referenceSpp && std::find(own.begin(), own.end(), r.referenceSpp) == own.end())
            own.push_back(r.referenceSpp);
    std::ostringstream s;
    bool all = true;
    for (const bench::Record& r : res.records) all = all && r.referenceSpp != res.settings.referenceSpp;
    if (own.empty()) s << res.settings.referenceSpp << " spp";
    else {
        for (std::size_t i = 0; i < own.size(); ++i) s << (i ? ", " : "") << own[i];
        if (all) s << " spp (set by the scenarios)";
        else s << " spp where a scenario sets its own, else " << res.settings.referenceSpp << " spp";
    }
    return s.str();
}

int runBenchCommand(const BenchOptions& o) {
    const platform::Backend backend = platform::parseBackend(o.backend);
    const auto assets = scene::defaultAssetsRoot();
    bench::RunOptions run;
    if (!(o.flythroughSamples >= 1 && o.flythroughSamples <= 1000))
        throw InputError("--flythrough-samples", "must be in 1..1000");
    if (!(o.flickerFrames >= 1 && o.flickerFrames <= 120)) throw InputError("--flicker-frames", "must be in 1..120");
    run.suite = o.quick ? bench::quickSuite(assets)
                        : bench::fullSuite(assets, o.flythroughSamples, &run.flythroughFromFile, o.flickerFrames);
    run.suiteName = o.quick ? "quick" : "full";
    bench::filterScenarios(run.suite, o.only);
    if (!o.size.empty()) std::tie(run.suite.width, run.suite.height) = parseSize("--size", o.size);
    if (o.frames != 0) {
        if (o.frames < 1 || o.frames > 100000) throw InputError("--frames", "must be in 1..100000");
        run.suite.timedFrames = o.frames;
    }
    if (o.warmup != -1) {
        if (o.warmup < 0 || o.warmup > 10000) throw InputError("--warmup", "must be in 0..10000");
        run.suite.warmupFrames = o.warmup;
    }
    if (o.refSpp != 0) {
        if (o.refSpp < 1 || o.refSpp > 4096) throw InputError("--ref-spp", "must be in 1..4096");
        run.suite.referenceSpp = o.refSpp;
    }
    if (!(o.maxLevel0Seconds >= 0 && o.maxLevel0Seconds <= 1e7))
        throw InputError("--max-level0-seconds", "must be in 0..1e7 seconds");
    run.suite.maxLevel0Seconds = o.maxLevel0Seconds;
    if (o.list) {
        for (const bench::Scenario& s : run.suite.scenarios) {
            std::cout << s.group << "\t" << s.name << "\t" << s.sceneFile.filename().string() << "\t" << s.views.size()
                      << " view(s)\tpolicies:";
            for (const bench::Policy& p : run.suite.policies)
                if (s.policies.empty() || std::find(s.policies.begin(), s.policies.end(), p.name) != s.policies.end())
                    std::cout << " " << p.name;
            std::cout << "\n";
        }
        if (!o.quick && !run.flythroughFromFile)
            std::cout << "(fly-through: built-in keyframes; assets/paths/paper_5_2_204_trees_flythrough.json is missing)\n";
        return 0;
    }
    // The output folder before any GL work: a typo must not cost a long run.
    const std::filesystem::path out(o.out);
    std::error_code ec;
    std::filesystem::create_directories(out, ec);
    if (!std::filesystem::is_directory(out, ec)) throw InputError(o.out, "cannot create the output folder");
    run.cacheDir = o.noCache ? std::filesystem::path() : out / "cache";
    if (o.images) run.imagesDir = out / "images";
    run.backend = backend;
    run.command = commandLine(o);
    ProgressBar progress("bench");
    run.progress = [&](int d, int t) { progress.update(d, t); };
    run.warn = [](const std::string& w) { std::cerr << "conifer: warning: " << w << "\n"; };

    const bench::BenchResults res = bench::runBench(run);
    bench::writeResults(out, res);

    std::cout << "conifer bench (" << res.settings.suite << ") on " << res.machine.glRenderer << " ("
              << res.machine.backend << "), " << res.machine.cpuModel << ", " << res.machine.threads << " threads; "
              << res.settings.timedFrames << " timed frames after " << res.settings.warmupFrames
              << " warm-up, references " << referenceSppText(res) << " (" << res.settings.referencesCached
              << " cached, " << res.settings.referencesRendered << " rendered); " << res.settings.wallSeconds << " s\n\n"
              << bench::markdownTable(res.records) << "\n";
    std::cout << "paper s: the seed's own time for that scene, one image by a cone-tracer on its hardware.\n\n";
    for (const std::string& l : bench::headlineLines(res.records)) std::cout << "headline: " << l << "\n";
    for (const std::string& l : bench::scalingLines(res.records)) std::cout << "scaling: " << l << "\n";
    for (const bench::Record& r : res.records)
        if (r.level != "0" && !r.lodDrawn && r.treesPerLevelMean[0] > 0)
            std::cout << "note: " << r.scenario << " / " << r.policy
                      << ": every tree was drawn at level 0 (the renderer has no analytic level here)\n";
    std::cout << "wrote " << (out / "results.json").string() << ", results.csv and results.md\n";
    if (o.noPlots) return 0;
    // After the results are on disk: a missing matplotlib costs no measurement.
    const auto plots = bench::writeBenchPlots(out / "plots", out / "results.csv");
    std::cout << "wrote " << plots.size() << " plot(s) in " << (out / "plots").string() << " (matplotlib)\n";
    return 0;
}

} // namespace

void addBenchCommand(CLI::App& app, Action& action) {
    auto o = std::make_shared<BenchOptions>();
    CLI::App* cmd = app.add_subcommand("bench", "Frame time against error per scenario and level-of-detail policy");
    cmd->add_flag("--quick", o->quick, "Smoke subset: one 5.1 and one 5.2 scene, level 0 and auto, 320x180");
    cmd->add_option("--out", o->out, "Output folder (results.json, results.csv, results.md, plots/, cache/)")
        ->capture_default_str();
    cmd->add_option("--size", o->size, "Bench image size WxH (default 640x360; quick 320x180)");
    cmd->add_option("--frames", o->frames, "Timed frames per view (default 10; quick 3)");
    cmd->add_option("--warmup", o->warmup, "Warm-up frames per view, not timed (default 2; quick 1)");
    cmd->add_option("--ref-spp", o->refSpp, "Samples per pixel of the level-0 references (default 64; quick 16)");
    cmd->add_option("--only", o->only,
                    "Comma-separated groups (5.1, 5.2, default, forest, flythrough, large, scale, resolution, species, look_away, shadows) or scenario names");
    cmd->add_option("--max-level0-seconds", o->maxLevel0Seconds,
                    "Skip level 0 and the reference of a scenario whose level-0 work is estimated longer "
                    "than this (world::estimateLevel0); its records say so")
        ->capture_default_str();
    cmd->add_option("--flythrough-samples", o->flythroughSamples, "Poses sampled along the fly-through path")
        ->capture_default_str();
    cmd->add_option("--flicker-frames", o->flickerFrames,
                    "Frames rendered from each fly-through pose on, 1/30 s apart, for flicker (1: none)")
        ->capture_default_str();
    cmd->add_option("--backend", o->backend, "Headless GL backend: auto, egl or osmesa")->capture_default_str();
    cmd->add_flag("--no-cache", o->noCache, "Render every reference afresh (and do not store it)");
    cmd->add_flag("--no-plots", o->noPlots, "Skip the plot step (python3-matplotlib)");
    cmd->add_flag("--images", o->images, "Write each scenario's reference, tree mask and policy frames to DIR/images");
    cmd->add_flag("--list", o->list, "Print the scenarios and policies that would run, and exit");
    cmd->callback([&action, o] { action = [o] { return runBenchCommand(*o); }; });
}

} // namespace conifer::app
