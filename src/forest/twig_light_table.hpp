#pragma once
// The twig level's light table (level 3, seed §4.2.3), computed once per prototype from its
// explicit needles: for each view direction and cone spacing, the twig's band opacity and
// which needles the eye actually sees, as a histogram over the needle azimuth relative to
// the eye's.
//
// Why a table: the seed's medium (Eq 13-21) and our needle-normalised medium (glsl/lib/twig.glsl)
// both treat the needles as independent elements of a homogeneous density. The real twig is
// not: radial needles are denser near the axis, the back half of a cone hides behind its own
// front half, successive cones shadow each other along the axis (math-notes, twig, "three
// reasons"). All three only change *which* needles are seen, and a needle's mean light per
// projected area does not depend on where along it the eye ray lands (its cross-section is
// the same everywhere). So with no shadowing between needles (level 0 and the LOD pass, see
// glsl/lod/twig_light.glsl), the twig's light is exactly
//     Σ over azimuths θ of share(θ) · R_needle(L, V, a(θ)),
// R_needle the exact level-1 forms (seed Eq 1, Eq 3, needle.glsl), share(θ) the fraction of
// the twig's visible area that belongs to needles at azimuth θ, which depends on V only.
// The table holds share(θ) in kTwigLightBins bins and the opacity, by ray casting the
// explicit capped cylinders (the same layout as forest/twig.hpp: golden-ratio turn per cone),
// averaged over the twig's roll.
//
// Frame: twig axis z, needle j of cone k at azimuth θ_kj (forest::needleAzimuthRad) from e1,
// turning towards e2 = z × e1. V = sin φ_V (cos ρ e1 + sin ρ e2) + cos φ_V z; a needle at θ is
// binned by θ − ρ in [−π, π): bin b covers [−π + b·2π/B, −π + (b+1)·2π/B). glsl/lod/twig_table.glsl
// reads the table.
#include <array>
#include <cstdint>
#include <filesystem>
#include <vector>

#include "forest/needle_cone.hpp"

namespace conifer::forest {

// Part of the disk cache's key: bump it with any change to what the table's ray cast computes.
constexpr int kTwigLightTableVersion = 1;
constexpr int kTwigLightBins = 32;                 // needle azimuth relative to the eye's
// What part of a needle the eye sees: its lateral surface in quarters of its projected width
// u in [−1, −½), [−½, 0), [0, ½), [½, 1], or an end cap. With e1 the unit projection of V
// normal to the needle axis a and e2 = a × e1, the visible lateral normals are
// N = cos α e1 + sin α e2, α in [−π/2, π/2], u = sin α. An unhidden needle shows its quarters
// alike; hidden ones show their centre or one side more (where needles lie like shingles),
// and seen along a needle its cap is a large part of it.
constexpr int kTwigLightParts = 5;
// View nodes φ_V(t) = π t − (1/3) sin(2π t), t = i / (kTwigLightViews − 1): 1.25° apart along the
// axis, where a dense twig's visible layer changes fastest, 6.25° in side views.
constexpr int kTwigLightViews = 49;
constexpr int kTwigLightSpacings = 17;             // dh / l = kTwigLightSpacing0 · 2^(j/2), to 6.4
constexpr double kTwigLightSpacing0 = 0.025;
constexpr int kTwigLightCells = kTwigLightBins * kTwigLightParts;
constexpr int kTwigLightStride = 1 + kTwigLightCells; // per entry: view depth, then the cells

// One entry: the twig's band opacity (its screen band 2R wide, a long stretch of cones,
// normalised like tests/twig's ray caster) and the share of its visible area in each cell
// (bin b, part k) at index b · kTwigLightParts + k; the shares sum to 1.
struct TwigVisibleNeedles {
    double opacity = 0;
    std::array<double, kTwigLightCells> share{};
    std::int64_t raysCast = 0;
};

// Ray casts a long twig of needles `needles` (N, r, l, φ; its dh is replaced by
// dhOverL · l) seen at φ_V (radians from the axis, in (0, π)): batches of 2000 primary rays
// stratified over the band, at random rolls, until `hits` rays have hit a needle or
// `maxRays` are cast. No shadow rays: the shares do not depend on the light.
TwigVisibleNeedles twigVisibleNeedles(const NeedleParams& needles, double dhOverL, double phiV, int hits,
                                      int maxRays, std::uint64_t seed);

// The spacing row for dh / l (fractional; clamped to the table).
double twigLightSpacingRow(double dhOverL);
// φ_V of view node i.
double twigLightViewAngle(int viewIndex);

// entries[(row · kTwigLightViews + view) · kTwigLightStride + k]: k = 0 the view depth
// D = −ln(1 − opacity / e) · sin φ_V, e = 1 + 2r/R the band's edge (the tips' caps) over R
// (smooth in φ_V, finite on the axis where an endless twig's opacity goes to e), k = 1 + c the
// share of cell c. Rows are computed for the spacings
// [minDhOverL, maxDhOverL] that the prototype's twigs use (the two rows around each end), the
// others copy the nearest computed row; views along the axis (φ_V = 0, π) see every azimuth
// alike (each bin the mean over the bins of its neighbour's parts) and take its depth.
struct TwigLightTable {
    std::vector<float> entries;
    int firstRow = 0, lastRow = 0; // the rows computed
    std::int64_t raysCast = 0;
    double seconds = 0;            // wall time to compute (or read)
    int rowsFromCache = 0;
};

// hitsPerView, maxRaysPerView: per (view, row) entry, as twigVisibleNeedles; threads: 0 =
// std::thread's hardware count. cacheDir: where computed rows are kept (one file per row, keyed
// by everything the row depends on: N, r/l, φ, the row, the ray budget, the seed and the table
// layout; a row is scale-free), empty for none. A missing, unreadable or mismatched file is
// computed afresh; a cache that cannot be written is skipped silently (it is only a cache).
TwigLightTable twigLightTable(const NeedleParams& needles, double minDhOverL, double maxDhOverL,
                              int hitsPerView = 12000, int maxRaysPerView = 150000, std::uint64_t seed = 1,
                              int threads = 0, const std::filesystem::path& cacheDir = {});

// $CONIFER_CACHE_DIR (empty or "off": no cache), else $XDG_CACHE_HOME/conifer, else
// $HOME/.cache/conifer, else none.
std::filesystem::path defaultTwigLightCacheDir();

} // namespace conifer::forest
