#include "render/table_cache.hpp"

#include "core/atomic_file.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include <unistd.h>

#include "scene/scene.hpp" // fnv1aHex

namespace conifer::render {

namespace {

// The resolutions LodPass asks for (lod.hpp's defaults: 512 rows x 4 rolls for the cone union,
// 128 rows x 2 rolls for the twig overlap).
constexpr int kConeRows = 512, kConeRolls = 4, kTwigRows = 128, kTwigRolls = 2;
// render::stripOverlapTable's defaults; a change to its code must bump kStripOverlapVersion.
constexpr int kStripViews = 8, kStripRolls = 2, kStripSpp = 4, kStripOverlapVersion = 1;
// render::crownOverlapTable's code; a change to it must bump this (4: Newton from the previous
// footprint's scale; 5: level 3's azimuth cells).
constexpr int kCrownOverlapVersion = 5;

// `key`, a newline and `bytes` (core/atomic_file.hpp: never a truncated file under the real name).
void writeFile(const std::filesystem::path& file, const std::string& key, const void* data, std::size_t bytes) {
    writeFileAtomically(file, [&](std::ostream& out) {
        out << key << '\n';
        out.write(static_cast<const char*>(data), static_cast<std::streamsize>(bytes));
    });
}

// A table stored by writeFile: `key`, a newline and exactly sizeof(T) bytes.
template <class T>
bool readFile(const std::filesystem::path& file, const std::string& key, T& out) {
    std::ifstream in(file, std::ios::binary);
    if (!in) return false;
    std::string stored;
    if (!std::getline(in, stored) || stored != key) return false;
    in.read(reinterpret_cast<char*>(&out), sizeof out);
    if (!in) return false;
    in.peek();
    return in.eof(); // exactly the expected size
}

} // namespace

std::string needleTablesKey(const forest::NeedleParams& np) {
    char buf[512];
    std::snprintf(buf, sizeof buf,
                  "conifer needle tables v%d; N %d r %.17g l %.17g phi %.17g; cone union %d entries %d rows %d rolls; "
                  "twig overlap %d views %d spacings from %.17g, reach %d far %d, %d rows %d rolls; float %zu",
                  kNeedleTablesVersion, np.needlesPerCone, np.needleRadiusWorld, np.needleLengthWorld,
                  np.needleAngleRad, kConeUnionEntries, kConeRows, kConeRolls, kTwigOverlapViews,
                  kTwigOverlapSpacings, kTwigOverlapSpacing0, kTwigOverlapMaxReach, kTwigOverlapMaxCones,
                  kTwigRows, kTwigRolls, sizeof(float));
    return buf;
}

std::filesystem::path defaultTableCacheDir() {
    if (const char* d = std::getenv("CONIFER_CACHE_DIR")) {
        const std::string s = d;
        if (s.empty() || s == "off") return {};
        return s;
    }
    if (const char* x = std::getenv("XDG_CACHE_HOME"); x && *x) return std::filesystem::path(x) / "conifer";
    if (const char* h = std::getenv("HOME"); h && *h) return std::filesystem::path(h) / ".cache" / "conifer";
    return {};
}

template <class T, class Compute>
const T& NeedleTableCache::lookup(std::map<std::string, T>& memory, const std::string& key, const char* stem,
                                  Compute&& compute) {
    if (auto it = memory.find(key); it != memory.end()) {
        ++memoryHits_;
        return it->second;
    }
    T t{};
    const std::filesystem::path file =
        dir_.empty() ? std::filesystem::path() : dir_ / (std::string(stem) + "-" + scene::fnv1aHex(key) + ".bin");
    if (!file.empty() && readFile(file, key, t)) {
        ++diskHits_;
    } else {
        t = compute();
        ++computed_;
        if (!file.empty()) writeFile(file, key, &t, sizeof t);
    }
    return memory.emplace(key, t).first->second;
}

const NeedleTables& NeedleTableCache::get(const forest::NeedleParams& needles) {
    const auto start = std::chrono::steady_clock::now();
    const NeedleTables& t = lookup(memory_, needleTablesKey(needles), "needle-tables", [&] {
        NeedleTables n;
        n.coneUnion = coneUnionTable(needles, kConeRows, kConeRolls);
        n.twigOverlap = twigOverlapTable(needles, kTwigRows, kTwigRolls);
        return n;
    });
    ms_ += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    return t;
}

const StripOverlapTable& NeedleTableCache::stripOverlap(const forest::NeedleParams& np, int coneCount,
                                                        double spacingWorld) {
    const auto start = std::chrono::steady_clock::now();
    const int cones = std::clamp(coneCount, 1, kStripOverlapMaxCones);
    char buf[512];
    std::snprintf(buf, sizeof buf,
                  "conifer strip overlap v%d; N %d r %.17g l %.17g phi %.17g; cones %d dh %.17g; %d widths from %.17g, "
                  "%d views %d rolls %d spp; float %zu",
                  kStripOverlapVersion, np.needlesPerCone, np.needleRadiusWorld, np.needleLengthWorld,
                  np.needleAngleRad, cones, spacingWorld, kStripOverlapWidths, kStripOverlapWidth0, kStripViews,
                  kStripRolls, kStripSpp, sizeof(float));
    const StripOverlapTable& t = lookup(strips_, std::string(buf), "needle-strips", [&] {
        return stripOverlapTable(np, cones, spacingWorld, kStripViews, kStripRolls, kStripSpp);
    });
    ms_ += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    return t;
}

} // namespace conifer::render

namespace conifer::render {

const CrownOverlapTable& NeedleTableCache::crownOverlap(const CrownOverlapInputs& in) {
    const auto start = std::chrono::steady_clock::now();
    const forest::TreeModel& m = *in.tree;
    const forest::NeedleParams& np = m.cone.params;
    // The twigs as the table reads them: placement, cone count, spacing.
    std::string twigs;
    for (const forest::TwigPlacement& t : m.twigs) {
        const double v[8] = {t.base.x, t.base.y, t.base.z, t.axis.x, t.axis.y, t.axis.z,
                             static_cast<double>(t.coneCount), forest::twigConeSpacingWorld(m.cone, t)};
        twigs.append(reinterpret_cast<const char*>(v), sizeof v);
    }
    // The wood, which both composites include (its segments' placement and radii).
    std::string wood;
    for (const forest::BranchSegment& g : m.segments) {
        const double v[9] = {g.base.x, g.base.y, g.base.z, g.axis.x, g.axis.y, g.axis.z,
                             g.lengthWorld, g.radiusBaseWorld, g.radiusTopWorld};
        wood.append(reinterpret_cast<const char*>(v), sizeof v);
    }
    const CrownOverlapSampling sampling = crownOverlapSamplingFor(m);
    const std::string tables(reinterpret_cast<const char*>(in.coneUnion.data()), sizeof in.coneUnion);
    const std::string overlap(reinterpret_cast<const char*>(in.twigOverlap.data()), sizeof in.twigOverlap);
    char buf[768];
    std::snprintf(buf, sizeof buf,
                  "conifer crown overlap v%d; N %d r %.17g l %.17g phi %.17g; R %.17g reach %.17g; "
                  "%zu twigs fnv %s; "
                  "%zu wood fnv %s; cone union fnv %s; twig overlap fnv %s; %d views %d azimuth "
                  "cells (%d samples) %d footprints from %.17g, "
                  "%d azimuths %d spp, union cell %.17g R, newton %d tol %.17g, mirror %d shift %d "
                  "azimuth factor %d; float %zu",
                  kCrownOverlapVersion, np.needlesPerCone, np.needleRadiusWorld,
                  np.needleLengthWorld, np.needleAngleRad, m.cone.rimRadiusWorld,
                  m.cone.axialReachWorld, m.twigs.size(), scene::fnv1aHex(twigs).c_str(),
                  m.segments.size(), scene::fnv1aHex(wood).c_str(), scene::fnv1aHex(tables).c_str(),
                  scene::fnv1aHex(overlap).c_str(), kCrownOverlapViews, kCrownOverlapAzimuthCells,
                  kCrownOverlapAzimuthSamples, kCrownOverlapFootprints, kCrownOverlapFootprint0,
                  sampling.azimuths, sampling.samplesPerPixel, sampling.unionCellOverR,
                  sampling.newtonIterations, sampling.tolerance, int(sampling.mirror),
                  int(sampling.shiftGrid), int(sampling.azimuthFactor), sizeof(float));
    const CrownOverlapTable& t = lookup(crowns_, std::string(buf), "crown-overlap", [&] {
        ++crownComputed_;
        return crownOverlapTable(in, sampling);
    });
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    ms_ += ms;
    crownMs_ += ms;
    return t;
}

} // namespace conifer::render
