#pragma once
// Level 4's per-prototype tables (render/lod_tree.hpp, steps 2-6: the density grid, the
// direction, opacity and light tables, the clumping index) cost 1.3-2.4 s a prototype on
// llvmpipe, and the eye's view, the sun's view and the sky grids each need them. So they are
// computed once per process and key, kept here in memory, and on disk beside the needle
// tables (render/table_cache.hpp), one file per prototype:
//   <dir>/tree-volume-<fnv1a-64 of the key>.bin
// the key text on the first line, then the payload (grid size, box, cell, element count; the
// density, direction, opacity, light, layered-coverage and clumping arrays, raw), then the
// payload's FNV-1a 64 checksum. A file is read only if its key equals the wanted one, every
// size is the expected one and the checksum matches; else the tables are recomputed and the
// file rewritten (through a temporary name and a rename, as the needle tables).
//
// The key holds everything the tables depend on: the level-3 elements (twigs and wood
// segments, as bytes), the tree's bounds (the grid's box) and bounding sphere, the twig rim
// radius, the needle parameters and the needle tables the twigs' coverage reads (their
// floats' hash), the needle and bark shininess (the light table; the diffuse colours are
// uniforms of the draw, not in the tables), the tables' sizes, the format version, the
// compute shaders' preprocessed sources (their hash) and the GL renderer that ran them (a
// different driver rounds differently). A change to the CPU steps (3 and 6) must bump
// kTreeVolumeTablesVersion.
#include "render/lod_tree.hpp"

#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace conifer::render {

constexpr int kTreeVolumeTablesVersion = 7; // 2: Ω calibrated at lim3's pixel (48 px), not 24 px;
                                             // 3: on level 3 with its crown overlap scales;
                                             // 4: on level 3's strips as drawn (resolved twigs, wood);
                                             // 5: Ω on the twigs' extinction only
                                             // 6: level 3's resolved twigs drawn to the last cone's tip;
                                             // 7: the opacity table's twig share at the fitted Ω

// What the tables depend on besides the prototype: the compute shaders' sources and the GL
// renderer (treeVolumeTablesEnvironment reads them from the current context).
std::string treeVolumeTablesEnvironment(const gl::ShaderLibrary& shaders);
// The key text (one line). No GL.
std::string treeVolumeTablesKey(const TreeVolumeInputs& in, const std::string& environment);

class TreeVolumeTableCache {
public:
    // dir empty: memory only.
    explicit TreeVolumeTableCache(std::filesystem::path dir) : dir_(std::move(dir)) {}

    // The tables of each input, in order: from memory, else the disk, else computed (the
    // compute programs built once for all the misses) and written. The references stay valid
    // as long as the cache.
    std::vector<const TreeVolumeTables*> get(const gl::ShaderLibrary& shaders, const std::vector<TreeVolumeInputs>& inputs);
    const TreeVolumeTables& get(const gl::ShaderLibrary& shaders, const TreeVolumeInputs& in) {
        return *get(shaders, std::vector<TreeVolumeInputs>{in}).front();
    }

    int memoryHits() const { return memoryHits_; }
    int diskHits() const { return diskHits_; }
    int computed() const { return computed_; }
    double milliseconds() const { return ms_; } // time spent in get()
    const std::filesystem::path& dir() const { return dir_; }
    // The file of `key` (empty without a folder).
    std::filesystem::path file(const std::string& key) const;

private:
    std::filesystem::path dir_;
    std::map<std::string, TreeVolumeTables> memory_; // a map: its nodes do not move
    int memoryHits_ = 0, diskHits_ = 0, computed_ = 0;
    double ms_ = 0;
};

// The file format (see above), for tests: false, leaving `out` unspecified, unless the file is
// exactly a payload of the sizes the tables have, under `key`, with a matching checksum.
bool readTreeVolumeTables(const std::filesystem::path& file, const std::string& key, TreeVolumeTables& out);
void writeTreeVolumeTables(const std::filesystem::path& file, const std::string& key, const TreeVolumeTables& t);

} // namespace conifer::render
