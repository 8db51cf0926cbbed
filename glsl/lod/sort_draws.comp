#version 450 core
// GPU-driven level frames, step 2 (lod/gpu_lod.glsl): the frame's draw keys sorted ascending in
// (group, ~distance bits, draw id) by a least-significant-digit radix sort, O(n) per digit:
// 6-bit digits (64 bins) over the key's 31 + uGroupBits bits above the draw id (6 digits for
// 34 bits), two dispatches a digit and one count before the first (render::DrawKeySort):
//   uMode 1, count:   the first digit only: each work group the digits of its tile of
//                     TILE_KEYS keys (tileDigits, digit-major: [digit * tiles + tile]);
//   uMode 2, scan:    one work group, the exclusive prefix sum of tileDigits (each tile's first
//                     place for each digit), and nextTileDigits zeroed;
//   uMode 3, scatter: each work group ranks its tile's keys per digit in shared memory, in the
//                     tile's order, and writes each key at its tile's place for its digit plus
//                     its rank (a stable pass); and counts the next digit of each key into the
//                     tile it lands in (nextTileDigits: atomic counts, so the same whatever the
//                     invocations' order), which spares the next digit its count pass.
//   uMode 4, one tile: where all the slots fit one tile (render::DrawKeySort: up to 1 024
//                     trees), every digit in one work group, the same stable ranking per digit
//                     (two dispatches in all, not 14: on llvmpipe each dispatch costs a wake-up
//                     of the driver's threads).
// The first digit reads cull_trees' slots (slot = draw id, unused slots all ones, skipped: they
// are compacted away), so the keys enter the sort in draw-id order; each pass is stable, so keys
// equal in (group, distance) keep the draw-id order: the result is the ascending order of the
// unique 64-bit keys, the order of the bitonic sort this replaces, whatever the order the GPU
// runs the invocations in. uMode 0, the prepare step (one invocation), sizes the indirect
// dispatches to the keys counted (lod/gpu_lod.glsl SortDispatch).
#include "lod/gpu_lod.glsl"

#define RADIX_BITS 6u
#define RADIX_BINS 64u
#define SORT_INVOCATIONS 64u // one per bin (digitBase)
#define KEYS_PER_INVOCATION 32u
#define TILE_KEYS 2048u // SORT_INVOCATIONS * KEYS_PER_INVOCATION
layout(local_size_x = 64) in; // SORT_INVOCATIONS, the scan's one work group too

// The pass's source is drawKeys (binding 13: cull_trees' slots in the first pass), its
// destination sortedKeys; render::DrawKeySort swaps the two buffers, and the two digit counts,
// between passes.
// (coherent: one tile reads in one digit what its invocations wrote in the last.)
layout(std430, binding = 27) coherent buffer SortedKeys { uvec2 sortedKeys[]; };
layout(std430, binding = 28) buffer TileDigits { uint tileDigits[]; };
layout(std430, binding = 29) buffer NextTileDigits { uint nextTileDigits[]; };

uniform int uMode;        // 0 prepare, 1 count, 2 scan, 3 scatter, 4 one tile
uniform int uDigits;      // one tile: the digits, from uShift up
uniform uint uShift;      // the digit's lowest bit in the 64-bit key
uniform int uSlotPass;    // 1: the first digit, over the uSlotCount slots (unused ones skipped)
uniform int uLastDigit;   // 1: no next digit to count
uniform uint uSlotCount;  // cull_trees' slots: two per instance

shared uint digitRanks[RADIX_BINS * SORT_INVOCATIONS]; // [digit * SORT_INVOCATIONS + invocation]
shared uint partials[SORT_INVOCATIONS];
shared uint digitBase[RADIX_BINS];

// The pass's key count and tiles: the slots in the first pass, then the keys counted.
uint passKeys() { return uSlotPass != 0 ? uSlotCount : sortDispatch[0]; }
uint passTiles() { return uSlotPass != 0 ? (uSlotCount + TILE_KEYS - 1u) / TILE_KEYS : sortDispatch[1]; }

// Bits [shift, shift + RADIX_BITS) of the 64-bit number (key.x << 32) | key.y.
uint keyDigit(uvec2 key, uint shift) {
    if (shift >= 32u) return (key.x >> (shift - 32u)) & (RADIX_BINS - 1u);
    if (shift + RADIX_BITS <= 32u) return (key.y >> shift) & (RADIX_BINS - 1u);
    return ((key.y >> shift) | (key.x << (32u - shift))) & (RADIX_BINS - 1u);
}

void prepare() {
    uint n = counters[LOD_STATS + LOD_STAT_DRAWS];
    uint tiles = (n + TILE_KEYS - 1u) / TILE_KEYS;
    sortDispatch[0] = n;
    sortDispatch[1] = tiles;
    sortDispatch[2] = tiles; // the scatter passes after the first: (tiles, 1, 1)
    sortDispatch[3] = 1u;
    sortDispatch[4] = 1u;
    sortDispatch[5] = (n + 63u) / 64u; // build_draws: local size 64
    sortDispatch[6] = 1u;
    sortDispatch[7] = 1u;
    // lod/tree_proxy.comp (local size 64): level 4's draws, the first group's.
    sortDispatch[8] = (counters[uint(LOD_PROGRAM_VOLUME)] + 63u) / 64u;
    sortDispatch[9] = 1u;
    sortDispatch[10] = 1u;
}

// Inclusive prefix sum of partials[] over the work group (Hillis and Steele); every invocation
// must call it.
void scanPartials(uint lt) {
    for (uint offset = 1u; offset < SORT_INVOCATIONS; offset *= 2u) {
        uint add = lt >= offset ? partials[lt - offset] : 0u;
        barrier();
        partials[lt] += add;
        barrier();
    }
}

bool usedKey(uint i, uint n, out uvec2 key) {
    key = i < n ? drawKeys[i] : LOD_NO_KEY;
    return i < n && (uSlotPass == 0 || key != LOD_NO_KEY);
}

void count() {
    uint lt = gl_LocalInvocationID.x, tile = gl_WorkGroupID.x;
    digitBase[lt] = 0u; // SORT_INVOCATIONS == RADIX_BINS
    barrier();
    uint n = passKeys(), first = tile * TILE_KEYS + lt * KEYS_PER_INVOCATION;
    for (uint j = 0u; j < KEYS_PER_INVOCATION; ++j) {
        uvec2 key;
        if (usedKey(first + j, n, key)) atomicAdd(digitBase[keyDigit(key, uShift)], 1u);
    }
    barrier();
    tileDigits[lt * passTiles() + tile] = digitBase[lt];
}

void scan() {
    // tileDigits[0, entries) in place, each invocation a run of consecutive entries.
    uint lt = gl_LocalInvocationID.x;
    uint entries = RADIX_BINS * passTiles();
    uint run = (entries + SORT_INVOCATIONS - 1u) / SORT_INVOCATIONS;
    uint first = lt * run, last = min(first + run, entries);
    uint sum = 0u;
    for (uint e = first; e < last; ++e) sum += tileDigits[e];
    partials[lt] = sum;
    barrier();
    scanPartials(lt);
    uint place = lt == 0u ? 0u : partials[lt - 1u];
    for (uint e = first; e < last; ++e) {
        uint c = tileDigits[e];
        tileDigits[e] = place;
        place += c;
    }
    // The next digit's counts, accumulated by this digit's scatter (over the keys' tiles).
    if (uLastDigit == 0) {
        uint next = RADIX_BINS * sortDispatch[1];
        for (uint e = lt; e < next; e += SORT_INVOCATIONS) nextTileDigits[e] = 0u;
    }
}

void scatter() {
    uint lt = gl_LocalInvocationID.x, tile = gl_WorkGroupID.x;
    uint n = passKeys(), tiles = passTiles(), first = tile * TILE_KEYS + lt * KEYS_PER_INVOCATION;
    for (uint d = 0u; d < RADIX_BINS; ++d) digitRanks[d * SORT_INVOCATIONS + lt] = 0u;
    for (uint j = 0u; j < KEYS_PER_INVOCATION; ++j) {
        uvec2 key;
        if (usedKey(first + j, n, key)) digitRanks[keyDigit(key, uShift) * SORT_INVOCATIONS + lt] += 1u;
    }
    barrier();
    // Exclusive prefix sum of digitRanks in digit-major order: entry (d, t) becomes the tile's
    // keys of digits below d plus those of digit d in invocations before t.
    const uint run = RADIX_BINS; // entries per invocation: RADIX_BINS * SORT_INVOCATIONS in all
    uint sum = 0u;
    for (uint e = lt * run; e < (lt + 1u) * run; ++e) sum += digitRanks[e];
    partials[lt] = sum;
    barrier();
    scanPartials(lt);
    uint place = lt == 0u ? 0u : partials[lt - 1u];
    for (uint e = lt * run; e < (lt + 1u) * run; ++e) {
        uint c = digitRanks[e];
        digitRanks[e] = place;
        place += c;
    }
    barrier();
    // Digit d's first place in the output, less its first place in the tile.
    digitBase[lt] = tileDigits[lt * tiles + tile] - digitRanks[lt * SORT_INVOCATIONS];
    barrier();
    uint nextTiles = sortDispatch[1], nextShift = uShift + RADIX_BITS;
    for (uint j = 0u; j < KEYS_PER_INVOCATION; ++j) {
        uvec2 key;
        if (!usedKey(first + j, n, key)) continue;
        uint d = keyDigit(key, uShift);
        // After this invocation's earlier keys of its digit: the tile's order is kept.
        uint at = digitBase[d] + digitRanks[d * SORT_INVOCATIONS + lt];
        digitRanks[d * SORT_INVOCATIONS + lt] += 1u;
        sortedKeys[at] = key;
        if (uLastDigit == 0) atomicAdd(nextTileDigits[keyDigit(key, nextShift) * nextTiles + at / TILE_KEYS], 1u);
    }
}

// Every digit of the keys of one tile (uSlotCount <= TILE_KEYS), back and forth between drawKeys
// (the slots: even digits read them) and sortedKeys, as count, scan and scatter do over tiles.
void oneTile() {
    uint lt = gl_LocalInvocationID.x, first = lt * KEYS_PER_INVOCATION;
    uint n = uSlotCount;
    for (int p = 0; p < uDigits; ++p) {
        bool even = p % 2 == 0;
        uint shift = uShift + uint(p) * RADIX_BITS;
        for (uint d = 0u; d < RADIX_BINS; ++d) digitRanks[d * SORT_INVOCATIONS + lt] = 0u;
        uvec2 keys[KEYS_PER_INVOCATION];
        for (uint j = 0u; j < KEYS_PER_INVOCATION; ++j) {
            uint i = first + j;
            keys[j] = i >= n ? LOD_NO_KEY : even ? drawKeys[i] : sortedKeys[i];
            bool used = i < n && (p > 0 || keys[j] != LOD_NO_KEY);
            if (!used) keys[j] = LOD_NO_KEY; // the keys are never all ones (the group is below all ones)
            else digitRanks[keyDigit(keys[j], shift) * SORT_INVOCATIONS + lt] += 1u;
        }
        barrier();
        const uint run = RADIX_BINS;
        uint sum = 0u;
        for (uint e = lt * run; e < (lt + 1u) * run; ++e) sum += digitRanks[e];
        partials[lt] = sum;
        barrier();
        scanPartials(lt);
        uint place = lt == 0u ? 0u : partials[lt - 1u];
        uint total = partials[SORT_INVOCATIONS - 1u];
        for (uint e = lt * run; e < (lt + 1u) * run; ++e) {
            uint c = digitRanks[e];
            digitRanks[e] = place;
            place += c;
        }
        barrier();
        for (uint j = 0u; j < KEYS_PER_INVOCATION; ++j) {
            if (keys[j] == LOD_NO_KEY) continue;
            uint d = keyDigit(keys[j], shift);
            uint at = digitRanks[d * SORT_INVOCATIONS + lt];
            digitRanks[d * SORT_INVOCATIONS + lt] += 1u;
            if (even) sortedKeys[at] = keys[j];
            else drawKeys[at] = keys[j];
        }
        n = total; // the slots compacted into the keys
        memoryBarrierBuffer();
        barrier();
    }
}

void main() {
    if (uMode == 0) {
        if (gl_GlobalInvocationID.x == 0u) prepare();
    } else if (uMode == 1) {
        count();
    } else if (uMode == 2) {
        scan();
    } else if (uMode == 3) {
        scatter();
    } else {
        oneTile();
    }
}
