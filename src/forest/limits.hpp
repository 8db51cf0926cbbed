#pragma once
// Limits that protect the machine from a scene or grammar that asks for too much. They are
// checked before the work starts (before the turtle walks, before placement), and a breach is
// an InputError that names the number asked for and the limit.
#include <cstdint>

namespace conifer::forest {

struct ForestLimits {
    std::int64_t maxTrees = 1'000'000;                  // instances per landscape
    std::int64_t maxSegmentsPerTree = 1'000'000;        // drawn branch segments
    std::int64_t maxTwigsPerTree = 1'000'000;           // L1/L2 twigs
    std::int64_t maxConesPerTwig = 10'000;              // n in L1(n)
    std::int64_t maxNeedlesPerTree = 50'000'000;        // explicit needles (level 0)
    // Explicit needles, all trees: 10 000 mature conifers carry ~5e9 (docs/species.md). Only
    // level 0 draws them all, and it says how long that would take before it starts
    // (world/level0_budget.hpp); the levels above draw cones and twigs.
    std::int64_t maxNeedlesPerLandscape = 20'000'000'000;
    int maxNeedlesPerCone = 4096;                       // N
    int maxBranchDepth = 4096;                          // nesting of [ ]
    int maxPlacementAttemptsPerTree = 1000;             // dart-throwing budget per tree
    // Largest length, radius or width one turtle module may give (metres): with at most
    // maxSegmentsPerTree segments, every coordinate and the bounding sphere stay finite
    // (F(1e308) made them infinite; see docs/robustness.md).
    double maxLengthWorld = 1e6;
};

} // namespace conifer::forest
