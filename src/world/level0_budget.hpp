#pragma once
// How long level 0 (every needle an explicit 8-sided prism, render/tree_pass.hpp) would take
// for a world, said before it starts: a 10 000-tree stand of mature conifers holds ~10^9
// needles, hours of llvmpipe, and the bench and `conifer render --level 0` must say so
// instead of running. No GL: the estimate is needles x samples / a needle rate, the rate
// measured on this project's reference machine (llvmpipe, LLVM 15, 2 cores; docs/species.md):
// level 0 is bound by its vertex work, ~28 triangles a needle, so its time follows the needle
// count and hardly the image size (README, Speed: 16x the pixels, 1.35x the time).
#include <cstdint>
#include <string>

#include "world/world.hpp"

namespace conifer::world {

// Needles per second of level 0 on the reference machine: 204 trees x 2048 needles in 0.86 s
// at 960x540 and 0.56 s at 320x180 on a lightly loaded machine (README, Speed: 4.9e5 /s),
// one mature Scots pine (4.9e5 needles, 1280x720) in 24 s a sample with the machine loaded by
// other builds (2e4 /s, docs/species.md). 1e5 /s is used: an order of magnitude, not a
// promise; a GPU is far faster.
constexpr double kLevel0NeedlesPerSecondReference = 1e5;

struct Level0Estimate {
    std::int64_t needles = 0;    // every needle of every instance (level 0 does not cull)
    int samplesPerPixel = 1;
    double seconds = 0;          // needles x spp / needlesPerSecond
    double needlesPerSecond = kLevel0NeedlesPerSecondReference;
};

inline Level0Estimate estimateLevel0(const World& world, int samplesPerPixel,
                                     double needlesPerSecond = kLevel0NeedlesPerSecondReference) {
    Level0Estimate e;
    e.needles = world.landscapeCounts.needles;
    e.samplesPerPixel = samplesPerPixel;
    e.needlesPerSecond = needlesPerSecond;
    e.seconds = static_cast<double>(e.needles) * samplesPerPixel / needlesPerSecond;
    return e;
}

// "about 19.5 h (7e+09 needles x 1 spp at 1e+05 needles/s, the rate measured on llvmpipe)"
inline std::string describeLevel0(const Level0Estimate& e) {
    char buf[200];
    const double s = e.seconds;
    if (s < 120) std::snprintf(buf, sizeof buf, "about %.0f s", s);
    else if (s < 7200) std::snprintf(buf, sizeof buf, "about %.0f min", s / 60);
    else std::snprintf(buf, sizeof buf, "about %.1f h", s / 3600);
    char rest[200];
    std::snprintf(rest, sizeof rest, " (%.3g needles x %d spp at %.2g needles/s, the rate measured on llvmpipe)",
                  static_cast<double>(e.needles), e.samplesPerPixel, e.needlesPerSecond);
    return std::string(buf) + rest;
}

} // namespace conifer::world
