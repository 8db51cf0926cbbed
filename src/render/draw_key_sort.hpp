#pragma once
// The GPU-driven frame's sort (glsl/lod/sort_draws.comp): the frame's draw keys, 64 bits each
// (lod/gpu_lod.glsl lodDrawKey: group, ~distance bits, draw id), ascending, by a
// least-significant-digit radix sort of 6-bit digits over the bits above the draw id: per digit
// a scan and a stable scatter that also counts the next digit, O(n) each, and a count before
// the first, so 2 dispatches a digit plus two whatever the number of trees (6 digits: 14
// dispatches; 2 where all the slots fit one tile, up to 1 024 trees). The input is cull_trees'
// slots (slot = draw id, unused slots all ones), so ties in (group, distance) keep the draw-id
// order: the order is the unique keys' ascending order, deterministic and the same on every driver.
#include <array>
#include <cstdint>

#include "gl/objects.hpp"
#include "gl/shader_library.hpp"

namespace conifer::render {

class DrawKeySort {
public:
    // lod/sort_draws.comp: TILE_KEYS, RADIX_BITS.
    static constexpr std::uint32_t kTileKeys = 2048;
    static constexpr int kRadixBits = 6;
    // The dispatch arguments the prepare step writes (bytes into dispatchArguments()): the
    // passes after the first, build_draws (one invocation per key, local size 64), level 4's
    // proxy fit (one per level-4 draw, counters[0], local size 64).
    static constexpr GLintptr kPassDispatchOffset = 8;
    static constexpr GLintptr kBuildDispatchOffset = 20;
    static constexpr GLintptr kProxyDispatchOffset = 32;

    // slotCount: the slots' capacity (two per instance); groupBits: lod/gpu_lod.glsl uGroupBits.
    DrawKeySort(const gl::ShaderLibrary& shaders, std::uint32_t slotCount, int groupBits);

    // Sorts the keys of `slots` (slotCount of them, the unused ones all ones; the buffer is
    // overwritten: it is the sort's second buffer); the key count is read from `counters`
    // (lod/gpu_lod.glsl Counters: LOD_STATS + LOD_STAT_DRAWS). The sorted keys are then
    // [0, count) of result(slots).
    void sort(GLuint slots, GLuint counters);
    GLuint result(GLuint slots) const { return digits_ % 2 == 1 ? sorted_.id() : slots; }
    GLuint dispatchArguments() const { return dispatch_.id(); }

    int digits() const { return digits_; }
    // Where every slot fits one tile, the whole sort is one work group: two dispatches.
    bool oneTile() const { return slotCount_ <= kTileKeys; }
    int dispatches() const { return oneTile() ? 2 : 2 + 2 * digits_; }
    // GPU memory: the sorted keys, the tiles' digit counts, the dispatch arguments.
    std::int64_t bytes() const { return bytes_; }

private:
    gl::Program program_;
    GLint mode_ = -1, shift_ = -1, slotPass_ = -1, lastDigit_ = -1;
    gl::Buffer sorted_, dispatch_;
    std::array<gl::Buffer, 2> tileDigits_; // this digit's tile counts, and the next digit's
    std::uint32_t slotCount_ = 0;
    int groupBits_ = 3, digits_ = 0;
    std::int64_t bytes_ = 0;
};

} // namespace conifer::render
