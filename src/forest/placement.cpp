#include "forest/placement.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>

#include <glm/geometric.hpp>

#include "core/error.hpp"
#include "core/rng.hpp"

namespace conifer::forest {

namespace {

std::string num(double v) {
    std::ostringstream s;
    s.precision(9);
    s << v;
    return s.str();
}

// Uniform grid over the extent for the spacing test. Cells are at least minSpacing wide, so a
// conflict can only come from the 3×3 cells around a candidate; the grid is capped at
// 1024×1024 cells, and each cell chains its points (head/next), so any spacing works.
class SpacingGrid {
public:
    SpacingGrid(double extent, double spacing) : half_(extent / 2), spacing2_(spacing * spacing) {
        const double cell = std::max(spacing, extent / 1024.0);
        cells_ = std::clamp(static_cast<int>(std::ceil(extent / cell)), 1, 1024);
        cellSize_ = extent / cells_;
        head_.assign(static_cast<std::size_t>(cells_) * static_cast<std::size_t>(cells_), -1);
    }

    bool isFree(double x, double z) const {
        const int cx = cellOf(x), cz = cellOf(z);
        for (int j = std::max(cz - 1, 0); j <= std::min(cz + 1, cells_ - 1); ++j)
            for (int i = std::max(cx - 1, 0); i <= std::min(cx + 1, cells_ - 1); ++i)
                for (int p = head_[index(i, j)]; p >= 0; p = next_[static_cast<std::size_t>(p)]) {
                    const double dx = xs_[static_cast<std::size_t>(p)] - x;
                    const double dz = zs_[static_cast<std::size_t>(p)] - z;
                    if (dx * dx + dz * dz < spacing2_) return false;
                }
        return true;
    }

    void add(double x, double z) {
        const std::size_t cell = index(cellOf(x), cellOf(z));
        xs_.push_back(x);
        zs_.push_back(z);
        next_.push_back(head_[cell]);
        head_[cell] = static_cast<int>(xs_.size() - 1);
    }

private:
    int cellOf(double v) const {
        return std::clamp(static_cast<int>(std::floor((v + half_) / cellSize_)), 0, cells_ - 1);
    }
    std::size_t index(int i, int j) const {
        return static_cast<std::size_t>(j) * static_cast<std::size_t>(cells_) +
               static_cast<std::size_t>(i);
    }

    double half_;
    double spacing2_;
    int cells_ = 1;
    double cellSize_ = 1;
    std::vector<int> head_;
    std::vector<int> next_;
    std::vector<double> xs_, zs_;
};

void validate(const ForestSpec& s, const TerrainQuery& terrain, const ForestLimits& limits) {
    const auto key = [&](const char* k) { return s.where + "." + k; };
    const std::string terrainKey = s.where + ": terrain";
    if (!std::isfinite(terrain.extentWorld) || terrain.extentWorld <= 0)
        throw InputError(terrainKey, "extent " + num(terrain.extentWorld) + " is not > 0");
    if (!terrain.height || !terrain.normal)
        throw InputError(terrainKey, "has no height or normal function");
    if (s.count < 0) throw InputError(key("count"), "is " + std::to_string(s.count) + ", < 0");
    if (!std::isfinite(s.densityPerKm2) || s.densityPerKm2 < 0)
        throw InputError(key("densityPerKm2"), "is " + num(s.densityPerKm2) + ", expected >= 0");
    if (s.count > 0 && s.densityPerKm2 > 0)
        throw InputError(s.where, "gives both count and densityPerKm2: give one");
    if (!std::isfinite(s.minSpacingWorld) || s.minSpacingWorld < 0)
        throw InputError(key("minSpacingWorld"), "is " + num(s.minSpacingWorld) + ", expected >= 0");
    if (std::isnan(s.minAltitudeWorld) || std::isnan(s.maxAltitudeWorld) ||
        s.minAltitudeWorld > s.maxAltitudeWorld)
        throw InputError(key("minAltitudeWorld"),
                         "range [" + num(s.minAltitudeWorld) + ", " + num(s.maxAltitudeWorld) +
                             "] is empty");
    if (!(s.maxSlopeDeg >= 0 && s.maxSlopeDeg <= 90))
        throw InputError(key("maxSlopeDeg"), "is " + num(s.maxSlopeDeg) + ", expected 0..90");
    if (!std::isfinite(s.minScale) || !std::isfinite(s.maxScale) || s.minScale <= 0 ||
        s.minScale > s.maxScale)
        throw InputError(key("minScale"), "range [" + num(s.minScale) + ", " + num(s.maxScale) +
                                              "] is not 0 < min <= max");
    if (!(s.colourVariation >= 0 && s.colourVariation <= 1))
        throw InputError(key("colourVariation"), "is " + num(s.colourVariation) +
                                                     ", expected 0..1");
    double weightSum = 0;
    for (std::size_t i = 0; i < s.prototypeWeights.size(); ++i) {
        const double w = s.prototypeWeights[i];
        if (!std::isfinite(w) || w < 0)
            throw InputError(s.where + ".prototypeWeights[" + std::to_string(i) + "]",
                             "is " + num(w) + ", expected >= 0");
        weightSum += w;
    }
    if (!s.prototypeWeights.empty() && weightSum <= 0)
        throw InputError(key("prototypeWeights"), "are all 0");
    if (s.attemptsPerTree < 1 || s.attemptsPerTree > limits.maxPlacementAttemptsPerTree)
        throw InputError(key("attemptsPerTree"),
                         "is " + std::to_string(s.attemptsPerTree) + ", expected 1.." +
                             std::to_string(limits.maxPlacementAttemptsPerTree));
    const std::size_t prototypes = std::max<std::size_t>(1, s.prototypeWeights.size());
    const double half = terrain.extentWorld / 2;
    for (std::size_t i = 0; i < s.explicitInstances.size(); ++i) {
        const TreeInstance& t = s.explicitInstances[i];
        const std::string k = s.where + ".instances[" + std::to_string(i) + "]";
        if (!(std::abs(t.position.x) <= half && std::abs(t.position.z) <= half))
            throw InputError(k + ".position", "(" + num(t.position.x) + ", " +
                                                  num(t.position.z) + ") is outside the terrain [" +
                                                  num(-half) + ", " + num(half) + "]^2");
        if (t.prototype >= prototypes)
            throw InputError(k + ".prototype", "is " + std::to_string(t.prototype) + ", there are " +
                                                   std::to_string(prototypes) + " prototypes");
        if (!std::isfinite(t.scale) || t.scale <= 0)
            throw InputError(k + ".scale", "is " + num(t.scale) + ", expected > 0");
        if (!std::isfinite(t.rotationY))
            throw InputError(k + ".rotationY", "is not finite");
    }
}

float terrainHeight(const TerrainQuery& terrain, const std::string& where, double x, double z) {
    const float y = terrain.height(static_cast<float>(x), static_cast<float>(z));
    if (!std::isfinite(y))
        throw InputError(where + ": terrain",
                         "height at (" + num(x) + ", " + num(z) + ") is " + num(y));
    return y;
}

} // namespace

std::int64_t requestedTreeCount(const ForestSpec& spec, double extentWorld) {
    if (spec.count > 0) return spec.count;
    const double areaKm2 = (extentWorld / 1000.0) * (extentWorld / 1000.0);
    const double trees = spec.densityPerKm2 * areaKm2;
    // Saturate rather than overflow: the caller compares with the limit.
    if (!(trees < 9.0e18)) return INT64_MAX;
    return std::llround(trees);
}

std::vector<TreeInstance> placeForest(const ForestSpec& spec, const TerrainQuery& terrain,
                                      std::uint64_t seed, PlacementReport* report,
                                      const ForestLimits& limits) {
    validate(spec, terrain, limits);
    const std::int64_t requested = requestedTreeCount(spec, terrain.extentWorld);
    const std::int64_t explicitCount = static_cast<std::int64_t>(spec.explicitInstances.size());
    if (requested > limits.maxTrees - explicitCount)
        throw InputError(spec.where + (spec.count > 0 ? ".count" : ".densityPerKm2"),
                         "asks for " + std::to_string(requested) + " random + " +
                             std::to_string(explicitCount) + " explicit trees, over the limit " +
                             std::to_string(limits.maxTrees));

    PlacementReport r;
    r.requested = requested;
    std::vector<TreeInstance> trees;
    trees.reserve(static_cast<std::size_t>(explicitCount + requested));
    const double extent = terrain.extentWorld;
    const double half = extent / 2;
    SpacingGrid grid(extent, spec.minSpacingWorld);
    const bool spaced = spec.minSpacingWorld > 0;

    for (TreeInstance t : spec.explicitInstances) {
        t.position.y = terrainHeight(terrain, spec.where, t.position.x, t.position.z);
        if (spaced) grid.add(t.position.x, t.position.z);
        trees.push_back(t);
    }
    r.explicitPlaced = explicitCount;

    // Cumulative prototype weights, in index order.
    std::vector<double> cumulative;
    double total = 0;
    std::uint32_t lastWeighted = 0; // where rounding puts pick == total
    for (std::size_t i = 0; i < spec.prototypeWeights.size(); ++i) {
        cumulative.push_back(total += spec.prototypeWeights[i]);
        if (spec.prototypeWeights[i] > 0) lastWeighted = static_cast<std::uint32_t>(i);
    }

    const double cosMaxSlope = std::cos(spec.maxSlopeDeg * std::numbers::pi / 180.0);
    const std::int64_t budget = requested * spec.attemptsPerTree;
    Rng positions(seed, 0);
    while (r.placed < requested && r.attempts < budget) {
        ++r.attempts;
        const double x = positions.uniform(-half, half);
        const double z = positions.uniform(-half, half);
        // Cheapest test first: the terrain may be costly to query.
        if (spaced && !grid.isFree(x, z)) {
            ++r.rejectedSpacing;
            continue;
        }
        const float y = terrainHeight(terrain, spec.where, x, z);
        if (y < spec.minAltitudeWorld || y > spec.maxAltitudeWorld) {
            ++r.rejectedAltitude;
            continue;
        }
        if (spec.maxSlopeDeg < 90) {
            const glm::dvec3 n(terrain.normal(static_cast<float>(x), static_cast<float>(z)));
            const double len = glm::length(n);
            if (!std::isfinite(len) || len == 0)
                throw InputError(spec.where + ": terrain",
                                 "normal at (" + num(x) + ", " + num(z) + ") is not a direction");
            // slope = angle between the normal and +Y; slope <= max  <=>  cos slope >= cos max.
            if (n.y / len < cosMaxSlope) {
                ++r.rejectedSlope;
                continue;
            }
        }
        // Per-tree attributes from their own stream: they don't shift when a rejection
        // changes how many position draws came before.
        Rng attributes(mixSeed(seed, static_cast<std::uint64_t>(r.placed)), 1);
        TreeInstance t;
        t.position = glm::vec3(static_cast<float>(x), y, static_cast<float>(z));
        const double rotation = attributes.uniform(0, 2 * std::numbers::pi);
        t.rotationY = spec.randomRotation ? static_cast<float>(rotation) : 0.0f;
        t.scale = static_cast<float>(attributes.uniform(spec.minScale, spec.maxScale));
        const double pick = attributes.uniform(0, total);
        t.prototype = lastWeighted;
        for (std::size_t i = 0; i < cumulative.size(); ++i)
            if (pick < cumulative[i]) { // zero weights repeat the previous value: never picked
                t.prototype = static_cast<std::uint32_t>(i);
                break;
            }
        for (int c = 0; c < 3; ++c)
            t.tint[c] = static_cast<float>(1 + spec.colourVariation * (2 * attributes.uniform() - 1));
        if (spaced) grid.add(x, z);
        trees.push_back(t);
        ++r.placed;
    }

    if (r.placed < requested) {
        std::ostringstream m;
        m << "placed " << r.placed << " of " << requested << " trees: " << r.attempts
          << " candidates tried (budget " << spec.attemptsPerTree << " per tree), rejected "
          << r.rejectedSpacing << " for spacing, " << r.rejectedAltitude << " for altitude, "
          << r.rejectedSlope << " for slope";
        if (spaced) {
            // Hexagonal packing is the densest: one tree per (√3/2)·d².
            const double densest = extent * extent / (std::sqrt(3.0) / 2 * spec.minSpacingWorld *
                                                      spec.minSpacingWorld);
            m << "; a spacing of " << spec.minSpacingWorld << " m allows at most about "
              << static_cast<std::int64_t>(densest) << " trees on " << extent << " m x " << extent
              << " m";
        }
        r.message = m.str();
    }
    if (report) *report = r;
    return trees;
}

} // namespace conifer::forest
