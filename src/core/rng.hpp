#pragma once
// A seeded, portable random number generator: the same seed gives the same sequence on
// every machine and compiler (no rand(), no std::uniform_*_distribution, whose output is
// implementation-defined). PCG32 (O'Neill 2014), seeded through SplitMix64.
#include <cstdint>

namespace conifer {

class Rng {
public:
    explicit Rng(std::uint64_t seed, std::uint64_t stream = 0);

    std::uint32_t nextU32();
    // Uniform in [0, 1), 53 random bits.
    double uniform();
    // Uniform in [lo, hi).
    double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
    // Uniform integer in [0, bound), unbiased (Lemire's method with rejection).
    std::uint32_t below(std::uint32_t bound);

private:
    std::uint64_t state_ = 0;
    std::uint64_t inc_ = 1;
};

// Mixes a value into a seed, so that sub-streams (per mountain, per tree) are independent
// and stable whatever order they are drawn in.
std::uint64_t mixSeed(std::uint64_t seed, std::uint64_t value);

} // namespace conifer
