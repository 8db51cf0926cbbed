#include "forest/counts.hpp"

#include <algorithm>

#include "core/error.hpp"

namespace conifer::forest {

TreeCounts countTree(const TreeModel& tree) {
    TreeCounts c;
    for (const BranchSegment& s : tree.segments) {
        if (s.order == 0) ++c.trunkSegments;
        else if (s.order == 1) ++c.order1Segments;
        else ++c.order2Segments;
    }
    c.twigs = static_cast<std::int64_t>(tree.twigs.size());
    for (const TwigPlacement& t : tree.twigs) c.cones += t.coneCount;
    c.needles = c.cones * tree.cone.params.needlesPerCone;
    return c;
}

TreeCounts seedCounts(std::int64_t branches, std::int64_t conesPerBranch,
                      std::int64_t needlesPerCone, std::int64_t trees) {
    // seed §5.1: cones = cones per branch × branches; needles = needles per cone × cones;
    // per landscape × trees.
    TreeCounts c;
    c.twigs = branches * trees;
    c.cones = conesPerBranch * branches * trees;
    c.needles = needlesPerCone * conesPerBranch * branches * trees;
    return c;
}

void checkLandscapeBudget(const std::vector<TreeCounts>& prototypes, std::int64_t trees,
                          const ForestLimits& limits, const std::string& where) {
    if (trees > limits.maxTrees)
        throw InputError(where, std::to_string(trees) + " trees, over the limit " +
                                    std::to_string(limits.maxTrees));
    std::int64_t heaviest = 0;
    for (const TreeCounts& p : prototypes) heaviest = std::max(heaviest, p.needles);
    // trees <= maxTrees (1e6 by default) and needles per tree <= maxNeedlesPerTree, so compare
    // by division to stay clear of overflow whatever the limits.
    if (heaviest > 0 && trees > limits.maxNeedlesPerLandscape / heaviest)
        throw InputError(where, std::to_string(trees) + " trees of up to " +
                                    std::to_string(heaviest) + " needles could need " +
                                    std::to_string(static_cast<double>(trees) *
                                                   static_cast<double>(heaviest)) +
                                    " needles, over the limit " +
                                    std::to_string(limits.maxNeedlesPerLandscape));
}

TreeCounts countLandscape(const std::vector<TreeCounts>& prototypes,
                          const std::vector<TreeInstance>& instances, const ForestLimits& limits,
                          const std::string& where) {
    TreeCounts total;
    for (std::size_t i = 0; i < instances.size(); ++i) {
        const std::uint32_t p = instances[i].prototype;
        if (p >= prototypes.size())
            throw InputError(where + ".instances[" + std::to_string(i) + "].prototype",
                             "is " + std::to_string(p) + ", there are " +
                                 std::to_string(prototypes.size()) + " prototypes");
        const TreeCounts& c = prototypes[p];
        total.trunkSegments += c.trunkSegments;
        total.order1Segments += c.order1Segments;
        total.order2Segments += c.order2Segments;
        total.twigs += c.twigs;
        total.cones += c.cones;
        total.needles += c.needles;
        if (total.needles > limits.maxNeedlesPerLandscape)
            throw InputError(where, "needles per landscape reach " +
                                           std::to_string(total.needles) + " at tree " +
                                           std::to_string(i) + ", over the limit " +
                                           std::to_string(limits.maxNeedlesPerLandscape));
    }
    return total;
}

PrototypeBytes prototypeBytes(const TreeModel& tree) {
    const TreeCounts c = countTree(tree);
    PrototypeBytes b;
    b.segmentBytes = c.segments() * static_cast<std::int64_t>(sizeof(BranchSegment));
    b.twigBytes = c.twigs * static_cast<std::int64_t>(sizeof(TwigPlacement));
    b.explicitNeedleBytes = c.needles * static_cast<std::int64_t>(sizeof(Needle));
    b.instanceBytes = static_cast<std::int64_t>(sizeof(TreeInstance));
    return b;
}

} // namespace conifer::forest
