// The GPU-driven frame's radix sort (render::DrawKeySort, glsl/lod/sort_draws.comp) against
// std::sort of the same 64-bit keys (lod/gpu_lod.glsl lodDrawKey: group, 31 bits of ~distance,
// draw id), through a headless GL context: random keys with ties in distance and group, equal
// distances everywhere, unused slots between the keys, key counts that are not powers of two
// and span several tiles (the tiles' passes) or fit one (the one-work-group sort), 0 and 1
// keys. The keys are unique (the draw id), so the order is defined and must be identical; and
// the prepare step's dispatch arguments must cover the keys.
#include "render/draw_key_sort.hpp"

#include "support/gl_suite.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cstdint>
#include <random>
#include <vector>

using namespace conifer;

namespace {

class DrawKeySortGl : public conifer::testing::GlSuite {};

constexpr int kGroupBits = 3;                // render::GpuLod's for its 5 groups
constexpr std::size_t kCounterWords = 5 + 9; // lod/gpu_lod.glsl: the groups, the statistics
constexpr std::size_t kDrawsWord = 5 + 8;    // LOD_STATS + LOD_STAT_DRAWS

// lod/gpu_lod.glsl lodDrawKey as one 64-bit number: group in the top kGroupBits bits, then
// 31 bits of ~floatBits(distance), then the draw id.
std::uint64_t drawKey(std::uint32_t group, float distance, std::uint32_t drawId) {
    const std::uint64_t d31 = ~std::bit_cast<std::uint32_t>(distance) & 0x7fffffffu;
    return (static_cast<std::uint64_t>(group) << (64 - kGroupBits)) | (d31 << (33 - kGroupBits)) |
           drawId;
}

struct Slots {
    std::vector<std::uint64_t> keys; // per slot, all ones where unused
    std::uint32_t volumeDraws = 0;   // group 0's keys (counters[0])
};

// Slot s holds draw id s with probability `fill` (else all ones, LOD_NO_KEY); distances from
// `distances` (ties) or, if empty, uniform in log over [0.01, 1e5] m.
Slots randomSlots(std::uint32_t slotCount, double fill, const std::vector<float>& distances,
                  std::uint32_t groups, std::uint32_t seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    Slots s;
    s.keys.assign(slotCount, ~std::uint64_t{0});
    for (std::uint32_t i = 0; i < slotCount; ++i) {
        if (u(rng) >= fill)
            continue;
        const std::uint32_t g = static_cast<std::uint32_t>(rng() % groups);
        const float d = distances.empty() ? static_cast<float>(std::pow(10.0, -2.0 + 7.0 * u(rng)))
                                          : distances[rng() % distances.size()];
        s.keys[i] = drawKey(g, d, i);
        if (g == 0)
            ++s.volumeDraws;
    }
    return s;
}

// Sorts the slots on the GPU; returns the sorted keys and the prepare step's dispatch words.
std::vector<std::uint64_t> gpuSort(const gl::ShaderLibrary& shaders, const Slots& s,
                                   std::vector<std::uint32_t>* dispatch) {
    const std::uint32_t slotCount = static_cast<std::uint32_t>(s.keys.size());
    std::vector<std::uint32_t> words(2 * slotCount); // (high, low) per key, as glm::uvec2
    std::uint32_t count = 0;
    for (std::uint32_t i = 0; i < slotCount; ++i) {
        words[2 * i] = static_cast<std::uint32_t>(s.keys[i] >> 32);
        words[2 * i + 1] = static_cast<std::uint32_t>(s.keys[i]);
        if (s.keys[i] != ~std::uint64_t{0})
            ++count;
    }
    std::vector<std::uint32_t> counters(kCounterWords, 0);
    counters[kDrawsWord] = count;
    counters[0] = s.volumeDraws;
    std::int64_t bytes = 0;
    gl::Buffer slots = gl::staticBuffer(words, bytes);
    gl::Buffer counterBuffer = gl::staticBuffer(counters, bytes);
    render::DrawKeySort sort(shaders, slotCount, kGroupBits);
    sort.sort(slots.id(), counterBuffer.id());
    std::vector<std::uint32_t> sorted(2 * std::max<std::uint32_t>(count, 1));
    if (count > 0)
        glGetNamedBufferSubData(sort.result(slots.id()), 0, static_cast<GLsizeiptr>(8 * count),
                                sorted.data());
    dispatch->assign(11, 0);
    glGetNamedBufferSubData(sort.dispatchArguments(), 0, 11 * 4, dispatch->data());
    std::vector<std::uint64_t> out(count);
    for (std::uint32_t i = 0; i < count; ++i)
        out[i] = (static_cast<std::uint64_t>(sorted[2 * i]) << 32) | sorted[2 * i + 1];
    return out;
}

std::vector<std::uint64_t> cpuSort(const Slots& s) {
    std::vector<std::uint64_t> keys;
    for (std::uint64_t k : s.keys)
        if (k != ~std::uint64_t{0})
            keys.push_back(k);
    std::sort(keys.begin(), keys.end());
    return keys;
}

void expectSameOrder(const gl::ShaderLibrary& shaders, const Slots& s) {
    std::vector<std::uint32_t> dispatch;
    const std::vector<std::uint64_t> gpu = gpuSort(shaders, s, &dispatch), cpu = cpuSort(s);
    ASSERT_EQ(gpu.size(), cpu.size());
    std::size_t firstDifference = gpu.size();
    for (std::size_t i = 0; i < gpu.size() && firstDifference == gpu.size(); ++i)
        if (gpu[i] != cpu[i])
            firstDifference = i;
    EXPECT_EQ(firstDifference, gpu.size())
        << "of " << gpu.size() << " keys in " << s.keys.size() << " slots";
    const std::uint32_t n = static_cast<std::uint32_t>(cpu.size());
    EXPECT_EQ(dispatch[0], n);
    EXPECT_EQ(dispatch[1],
              (n + render::DrawKeySort::kTileKeys - 1) / render::DrawKeySort::kTileKeys);
    EXPECT_EQ(dispatch[render::DrawKeySort::kBuildDispatchOffset / 4], (n + 63) / 64);
    EXPECT_EQ(dispatch[render::DrawKeySort::kProxyDispatchOffset / 4], (s.volumeDraws + 63) / 64);
}

TEST_F(DrawKeySortGl, NoKeysAndOneKey) {
    expectSameOrder(*shaders_, randomSlots(2, 0.0, {}, 5, 1));
    expectSameOrder(*shaders_, randomSlots(2000, 0.0, {}, 5, 2));
    Slots one;
    one.keys.assign(37, ~std::uint64_t{0});
    one.keys[23] = drawKey(4, 12.5f, 23);
    expectSameOrder(*shaders_, one);
    Slots first;
    first.keys.assign(2, ~std::uint64_t{0});
    first.keys[0] = drawKey(0, 0.0f, 0); // distance 0: the largest distance bits
    first.volumeDraws = 1;
    expectSameOrder(*shaders_, first);
}

TEST_F(DrawKeySortGl, RandomKeysWithTiesMatchStdSort) {
    // Within one tile (the one-work-group sort), at its limit and one past it, across a few
    // tiles, across many (not powers of two), and every slot used.
    expectSameOrder(*shaders_, randomSlots(1000, 0.6, {}, 5, 3));
    expectSameOrder(*shaders_, randomSlots(render::DrawKeySort::kTileKeys, 0.9, {}, 5, 10));
    expectSameOrder(*shaders_, randomSlots(render::DrawKeySort::kTileKeys + 1, 0.9, {}, 5, 11));
    expectSameOrder(*shaders_,
                    randomSlots(render::DrawKeySort::kTileKeys, 0.9, {3.0f, 3.0f, 40.0f}, 5, 12));
    expectSameOrder(*shaders_, randomSlots(5001, 0.6, {3.0f, 3.0f, 117.25f, 2048.0f, 0.5f}, 5, 4));
    expectSameOrder(*shaders_, randomSlots(77777, 0.35, {}, 5, 5));
    expectSameOrder(*shaders_, randomSlots(30011, 1.0, {}, 5, 6));
    // Distances that differ in the lowest bits only, and ties among them.
    std::vector<float> close;
    for (int i = 0; i < 40; ++i)
        close.push_back(std::nextafter(1000.0f, 1e9f) + static_cast<float>(i % 13) * 6.1e-5f);
    expectSameOrder(*shaders_, randomSlots(9000, 0.8, close, 5, 7));
}

TEST_F(DrawKeySortGl, EqualDistancesKeepTheDrawIdOrder) {
    // Every key in one group at one distance: the order is the draw ids' (the slots').
    expectSameOrder(*shaders_, randomSlots(6000, 0.5, {42.0f}, 1, 8));
    // One distance, several groups.
    expectSameOrder(*shaders_, randomSlots(6000, 0.5, {42.0f}, 5, 9));
}

TEST_F(DrawKeySortGl, DispatchesAreBoundedWhateverTheKeyCount) {
    const render::DrawKeySort small(*shaders_, 2, kGroupBits), large(*shaders_, 200000, kGroupBits);
    const render::DrawKeySort medium(*shaders_, 20000, kGroupBits);
    EXPECT_EQ(medium.dispatches(), large.dispatches());
    EXPECT_EQ(small.dispatches(), 2); // one tile: the prepare step and one work group
    EXPECT_EQ(large.dispatches(), 14);
    EXPECT_EQ(large.digits(), 6); // 34 bits above the draw id in 6-bit digits
}

} // namespace
