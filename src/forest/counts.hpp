#pragma once
// The complexity measures of seed §5.1 — branches, cones and needles per tree and per
// landscape — and the bytes a tree prototype holds versus the bytes of one instance.
//
// Seed §5.1 counts, per tree: total branches = (secondary branches) × 2 (each secondary
// branch M1/M3 has its mirror M2/M4), total cones = cones per branch × total branches,
// total needles = needles per cone × total cones; per landscape: × the number of trees.
// A "branch" there is a needle-bearing branch, i.e. one L1/L2 twig here, and the tables'
// column Nb_branches is already the total (16 = 8 mirrored pairs): 16 × 8 × 16 = 2048 as
// printed. Row (c) of the one-tree table prints 3840 for 24/8/16, which is 24 × 8 × 20: the
// formula gives 3072 (the four-tree row 24/8/16 prints 12288 = 4 × 3072, consistent with it).
#include <cstdint>
#include <string>
#include <vector>

#include "forest/limits.hpp"
#include "forest/placement.hpp"
#include "forest/tree.hpp"

namespace conifer::forest {

struct TreeCounts {
    std::int64_t trunkSegments = 0;  // order 0
    std::int64_t order1Segments = 0; // M1, M2 (and F on such an axis)
    std::int64_t order2Segments = 0; // M3, M4 (and F on such an axis)
    std::int64_t twigs = 0;          // the seed's needle-bearing branches (L1, L2)
    std::int64_t cones = 0;
    std::int64_t needles = 0;

    std::int64_t segments() const { return trunkSegments + order1Segments + order2Segments; }
    bool operator==(const TreeCounts&) const = default;
};

// Counts of one tree model, from its segments and twigs.
TreeCounts countTree(const TreeModel& tree);

// Seed §5.1 for a tree of `branches` needle-bearing branches (the tables' Nb_branches, i.e.
// already × 2), `conesPerBranch` cones each and `needlesPerCone` needles per cone, times
// `trees` trees. Segment counts are 0: the seed's formula doesn't count wood.
TreeCounts seedCounts(std::int64_t branches, std::int64_t conesPerBranch,
                      std::int64_t needlesPerCone, std::int64_t trees = 1);

// Sums the counts of each instance's prototype. Throws InputError (keys under `where`) when an
// instance names a prototype that isn't there, or as soon as the running needle total passes
// limits.maxNeedlesPerLandscape.
TreeCounts countLandscape(const std::vector<TreeCounts>& prototypes,
                          const std::vector<TreeInstance>& instances,
                          const ForestLimits& limits = {}, const std::string& where = "forest");

// Checks, before placement, that `trees` trees of the heaviest of `prototypes` stay within
// limits.maxNeedlesPerLandscape and limits.maxTrees. Throws InputError(where, ...) with the
// numbers.
void checkLandscapeBudget(const std::vector<TreeCounts>& prototypes, std::int64_t trees,
                          const ForestLimits& limits, const std::string& where);

// Bytes in this library's CPU structures (the renderer reports its own GPU buffers).
struct PrototypeBytes {
    std::int64_t segmentBytes = 0;        // segments × sizeof(BranchSegment)
    std::int64_t twigBytes = 0;           // twigs × sizeof(TwigPlacement)
    std::int64_t explicitNeedleBytes = 0; // needles × sizeof(Needle), if enumerated (level 0)
    std::int64_t instanceBytes = 0;       // sizeof(TreeInstance): what each further tree costs

    std::int64_t prototypeBytes() const { return segmentBytes + twigBytes + explicitNeedleBytes; }
};
PrototypeBytes prototypeBytes(const TreeModel& tree);

} // namespace conifer::forest
