#pragma once
// Runs a bench suite through a headless GL context: for each scenario, its level-0
// references and the same views without trees (cached, bench/reference_cache.hpp; their
// difference is the tree mask, bench/tree_metrics.hpp), then for each policy and view
// warm-up frames, timed frames (CPU wall time of render + glFinish, GPU time from the
// renderer's GL_TIMESTAMP queries where they bracket the work, fragment shader invocations
// where GL_ARB_pipeline_statistics_query exists), one 1-spp image compared with the
// reference on the tree pixels and over the whole frame, and, for a view with a camera
// motion, its following frames at 1 spp for flicker against the references' own. A scenario
// whose level-0 work is estimated over Suite::maxLevel0Seconds (world::estimateLevel0) runs
// without level 0 and without references: its records carry the estimate as reason and null
// errors (Record::level0SkipReason).
#include "bench/results.hpp"
#include "bench/suite.hpp"
#include "platform/gl_context.hpp"

#include <filesystem>
#include <functional>
#include <string>

namespace conifer::bench {

struct RunOptions {
    Suite suite;
    std::string suiteName = "full";
    std::filesystem::path cacheDir;   // empty: no cache
    // Non-empty: per scenario, its first view's reference, tree mask (the reference with the
    // other pixels dimmed) and each policy's 1-spp frame as PNG, to look at.
    std::filesystem::path imagesDir;
    platform::Backend backend = platform::Backend::Auto;
    std::string command;              // recorded in results.json
    bool flythroughFromFile = true;   // recorded
    // After each unit of work (one reference or one policy at one view).
    std::function<void(int done, int total)> progress;
    // GL debug messages and other warnings (e.g. "GL_ARB_pipeline_statistics_query missing").
    std::function<void(const std::string&)> warn;
};

// Throws GlUnavailable without a context, InputError for a bad scene or policy.
BenchResults runBench(const RunOptions& options);

} // namespace conifer::bench
