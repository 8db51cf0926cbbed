#include "core/rng.hpp"

namespace conifer {

namespace {
std::uint64_t splitMix64(std::uint64_t& x) {
    std::uint64_t z = (x += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}
} // namespace

Rng::Rng(std::uint64_t seed, std::uint64_t stream) {
    std::uint64_t s = seed;
    state_ = splitMix64(s);
    std::uint64_t t = stream ^ 0xDA3E39CB94B95BDBull;
    inc_ = (splitMix64(t) << 1u) | 1u;
    nextU32();
}

std::uint32_t Rng::nextU32() {
    const std::uint64_t old = state_;
    state_ = old * 6364136223846793005ull + inc_;
    const auto xorshifted = static_cast<std::uint32_t>(((old >> 18u) ^ old) >> 27u);
    const auto rot = static_cast<std::uint32_t>(old >> 59u);
    return (xorshifted >> rot) | (xorshifted << ((32u - rot) & 31u));
}

double Rng::uniform() {
    const std::uint64_t hi = nextU32() >> 5;  // 27 bits
    const std::uint64_t lo = nextU32() >> 6;  // 26 bits
    return static_cast<double>((hi << 26) | lo) * (1.0 / 9007199254740992.0); // 2^-53
}

std::uint32_t Rng::below(std::uint32_t bound) {
    if (bound == 0) return 0;
    std::uint64_t m = std::uint64_t(nextU32()) * bound;
    auto low = static_cast<std::uint32_t>(m);
    if (low < bound) {
        const std::uint32_t threshold = (0u - bound) % bound;
        while (low < threshold) {
            m = std::uint64_t(nextU32()) * bound;
            low = static_cast<std::uint32_t>(m);
        }
    }
    return static_cast<std::uint32_t>(m >> 32);
}

std::uint64_t mixSeed(std::uint64_t seed, std::uint64_t value) {
    std::uint64_t x = seed ^ (value * 0xD6E8FEB86659FD93ull);
    return splitMix64(x);
}

} // namespace conifer
