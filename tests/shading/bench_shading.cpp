// GPU cost per evaluation of the needle and cone shaders against the trivial identity probe
// (not run by ctest): ./bench_shading. 2^18 samples per evaluate() call.
#include "core/rng.hpp"
#include "gpu_fixture.hpp"

#include <benchmark/benchmark.h>
#include <glm/glm.hpp>

#include <cmath>

using namespace conifer;

namespace {
std::vector<std::vector<glm::vec4>> inputs(int count, int channels) {
    Rng rng(5);
    std::vector<std::vector<glm::vec4>> in(channels);
    auto unit = [&] {
        glm::vec3 v(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
        return glm::normalize(v + glm::vec3(1e-3f));
    };
    for (int i = 0; i < count; ++i) {
        in[0].push_back(glm::vec4(unit(), float(std::exp(rng.uniform(0, std::log(1e4))))));
        in[1].push_back(glm::vec4(unit(), float(rng.uniform(0.1, 1.4))));
        for (int k = 2; k < channels; ++k) in[k].push_back(glm::vec4(unit(), 0.01f));
    }
    return in;
}

void run(benchmark::State& state, const char* probe, int ins, int outs, int nodes) {
    auto& gpu = shading_test::Gpu::get();
    gl::GpuEvaluator eval{*gpu.shaders, probe, ins, outs};
    if (nodes >= 0) eval.setUniform("uConeNodes", nodes);
    const int count = 1 << 18;
    const auto in = inputs(count, ins);
    for (auto _ : state) benchmark::DoNotOptimize(eval.evaluate(in));
    state.SetItemsProcessed(state.iterations() * count);
}
} // namespace

BENCHMARK_CAPTURE(run, identity, "probe/identity.frag", 2, 2, -1)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(run, needle, "probe/needle.frag", 4, 2, -1)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(run, cone4, "probe/cone.frag", 3, 4, 4)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(run, cone8, "probe/cone.frag", 3, 4, 8)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(run, cone16, "probe/cone.frag", 3, 4, 16)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_MAIN();
