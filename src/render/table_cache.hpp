#pragma once
// The start-up tables of a needle kind (render/lod.hpp: coneUnionTable, twigOverlapTable),
// computed by exact scanline unions of the projected needles: about a second per needle
// kind here, so a stand of several species and variants would spend its start-up on them.
// They depend only on the needle parameters (N, r, l, phi) and the tables' own resolution,
// so they are cached on disk, one small file per needle kind, keyed by exactly that
// (tableKey), and shared in memory by the prototypes of one run that have the same needles.
//
// The folder: $CONIFER_CACHE_DIR if set ("off" or empty: no disk cache), else
// $XDG_CACHE_HOME/conifer, else $HOME/.cache/conifer, else none. A file is
// <dir>/needle-tables-<fnv1a-64 of the key>.bin: the key text on the first line, then the
// floats; it is read only if the stored key equals the wanted one and the size is right,
// else the tables are recomputed and the file rewritten (written to a temporary name and
// renamed, so a crash never leaves a truncated file under the real name). A change to the
// tables' code must bump kNeedleTablesVersion (it is part of the key).
#include "forest/needle_cone.hpp"
#include "render/crown_overlap.hpp"
#include "render/lod.hpp"
#include "render/tree_volume_cache.hpp"

#include <array>
#include <filesystem>
#include <map>
#include <string>
#include <tuple>

namespace conifer::render {

constexpr int kNeedleTablesVersion = 1;

struct NeedleTables {
    std::array<float, kConeUnionEntries> coneUnion{};
    TwigOverlapTable twigOverlap{};
};

// The key text: version, the needle parameters as exact doubles, the tables' sizes and
// resolutions. No GL.
std::string needleTablesKey(const forest::NeedleParams& needles);

// The cache folder (see above); empty when disabled.
std::filesystem::path defaultTableCacheDir();

class NeedleTableCache {
public:
    explicit NeedleTableCache(std::filesystem::path dir) : dir_(std::move(dir)), treeVolumes_(dir_) {}

    // The tables of `needles`: from memory, else from the disk, else computed (and written).
    // A folder that cannot be written is not an error: the tables are computed every run.
    const NeedleTables& get(const forest::NeedleParams& needles);

    // Level 1's strip overlap table (render::stripOverlapTable) of a twig of `coneCount` cones
    // (at most kStripOverlapMaxCones count) at spacing `spacingWorld`: cached the same way, in
    // a file of its own (needle-strips-<hash>.bin).
    const StripOverlapTable& stripOverlap(const forest::NeedleParams& needles, int coneCount, double spacingWorld);

    // Levels 2 and 3's crown overlap table (render/crown_overlap.hpp) of one prototype: keyed
    // by its needles, its twigs (every placement, hashed) and its cone and twig tables; cached
    // the same way (crown-overlap-<hash>.bin). 2-10 s per prototype on two loaded cores.
    const CrownOverlapTable& crownOverlap(const CrownOverlapInputs& in);

    int memoryHits() const { return memoryHits_; }
    int diskHits() const { return diskHits_; }
    int computed() const { return computed_; }
    double milliseconds() const { return ms_; } // time spent in get()
    // Of which the crown overlap tables (crownOverlap): their time, and how many were computed.
    double crownOverlapMilliseconds() const { return crownMs_; }
    int crownOverlapComputed() const { return crownComputed_; }
    const std::filesystem::path& dir() const { return dir_; }

    // Level 4's per-prototype tables (render/tree_volume_cache.hpp), in the same folder: one
    // cache for every pass that holds this one (the eye's levels, the sun's, the sky grids).
    TreeVolumeTableCache& treeVolumes() { return treeVolumes_; }
    const TreeVolumeTableCache& treeVolumes() const { return treeVolumes_; }

private:
    // `key`'s table: from `memory`, else from dir_/<stem>-<hash of key>.bin where that file holds
    // `key` and exactly a T after it, else compute() (and written there); the hits counted.
    template <class T, class Compute>
    const T& lookup(std::map<std::string, T>& memory, const std::string& key, const char* stem, Compute&& compute);

    std::filesystem::path dir_;
    TreeVolumeTableCache treeVolumes_;
    std::map<std::string, NeedleTables> memory_;
    std::map<std::string, StripOverlapTable> strips_;
    std::map<std::string, CrownOverlapTable> crowns_;
    int memoryHits_ = 0, diskHits_ = 0, computed_ = 0;
    double ms_ = 0;
    double crownMs_ = 0;
    int crownComputed_ = 0;
};

} // namespace conifer::render
