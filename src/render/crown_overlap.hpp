#pragma once
// The crown-level overlap of levels 2 and 3 (issue #16), without GL.
//
// Level 3 draws each twig narrower than a pixel as a strip at least a pixel wide whose alpha is
// the twig's true union (n cones, render::twigOverlapTable) over the strip's area; level 2 draws
// each cone as a sprite of whole pixels (its alpha chosen so that a twig's own sprites compose
// to the twig's union). Both blend the twigs of a crown as independent layers spread over
// whole pixels. The twigs of one whorl seen edge-on, though, project into one band a fraction
// of a pixel high, so their true overlap is that of correlated sub-pixel bands, larger than
// the product of their pixel alphas: levels 2 / 3 over-covered the complex pine by +14 / +42 %
// seen horizontally (docs/lod-accuracy.md, item 4).
//
// The crown overlap table holds, per view elevation, azimuth cell (level 3 of trees under
// kCrownOverlapCoarseTwigs twigs; the averaged scale elsewhere) and pixel footprint, the scale
// of every cone sprite's (level 2) or twig strip's (level 3) alpha for which the crown's layered
// composite equals the crown's union resolved below the pixel:
//   - union: each twig a medium of uniform coverage rho = (its true union, the same tables)
//     / (its cylinder's silhouette, radius R = l sin(phi), from the first apex to the last
//     cone's needle tips), and the wood opaque cylinders, composed on a grid of cells R / 4 as
//     independent layers per cell (twigs overlap as independent media below R; their bands
//     are resolved);
//   - layered: the strips or sprites exactly as glsl/lod/strip.vert / cone_point.vert place
//     and size them at that pixel, and the wood's strips, point-sampled samplesPerPixel^2 per
//     pixel as the rasteriser samples them, each sample 1 - prod(1 - alpha_i), the twigs' or
//     cones' alpha times s (the wood's is left alone: the wood program serves every level);
// both orthographic along the view, summed over kCrownOverlapAzimuths azimuths about the
// tree's vertical axis (instances turn about it: the elevation is the same in tree and world
// space). Entry i * kCrownOverlapFootprints + j is for the elevation of the direction to the
// eye crownOverlapElevation(i) (-90 + 15 i degrees: the horizontal is an entry, as the edge-on
// whorls make a sharp peak there; 35 degrees, where tests/lod measures too, falls between two,
// and the azimuths are fitted at 10 + 137.5 k degrees, tests/lod's views are elsewhere) and the pixel
// footprint pixel / R = kCrownOverlapFootprint0 * 2^j. The shaders read it bilinearly in the
// elevation and log2 of the footprint, clamped (crownOverlapScale, glsl/lod/crown_overlap.glsl).
//
// Both sums are point samples of the same integrands, so the grid's density sets their noise,
// not their mean: the table is computed on coarser grids than the dense sums the tests hold it
// to (kCrownOverlapTableSampling: the union on cells of R, 2x2 samples per pixel, 4 azimuths,
// each azimuth's grid shifted so that the whorls do not alias with one grid in every view),
// about 10x cheaper (docs/overlap.md, "Cost").
#include "forest/tree.hpp"
#include "render/lod.hpp"

#include <array>

#include <glm/vec3.hpp>

namespace conifer::render {

constexpr int kCrownOverlapViews = 13;
// Azimuth cells of the direction to the eye about the tree's vertical axis (tree space, cell a
// at 360 a / kCrownOverlapAzimuthCells degrees, read periodically): a young crown is not the
// same all round (the Scots pine's level 3 at 35 degrees: -2.5 ... +8.9 % with the azimuth
// against the azimuth-averaged scale). Each cell holds the averaged scale times a smooth
// azimuth factor (harmonics 1 and 2 of the scale fitted at kCrownOverlapAzimuthSamples evenly
// spaced azimuths: a whorl's 16-fold ripple aliases into harmonic 0 only, which is dropped).
constexpr int kCrownOverlapAzimuthCells = 8;
// The evenly spaced azimuths the factor is fitted at (level 3 of the dense-sampled trees only;
// 16 cost twice as much for the same errors on test_lod_tree_error's trees).
constexpr int kCrownOverlapAzimuthSamples = 8;
constexpr int kCrownOverlapFootprints = 9;
constexpr double kCrownOverlapFootprint0 = 0.5; // pixel / R of entry 0; entry 8 is 128 R
constexpr int kCrownOverlapAzimuths = 6; // golden-angle steps from 10 degrees
constexpr int kCrownOverlapSamples = 4; // per pixel side
constexpr double kCrownOverlapUnionCell = 0.25; // the resolved union's cell over R
// Entry (i * kCrownOverlapAzimuthCells + a) * kCrownOverlapFootprints + j: elevation i,
// azimuth cell a, footprint j.
constexpr int kCrownOverlapEntries =
    kCrownOverlapViews * kCrownOverlapAzimuthCells * kCrownOverlapFootprints;
using CrownOverlapLevel = std::array<float, kCrownOverlapEntries>;
// A table that scales nothing.
inline CrownOverlapLevel onesCrownOverlap() {
    CrownOverlapLevel t;
    t.fill(1.0f);
    return t;
}
struct CrownOverlapTable {
    CrownOverlapLevel cones{}; // level 2: the scale of each cone sprite's alpha
    CrownOverlapLevel twigs{}; // level 3: the scale of each unresolved twig strip's alpha
};

// Elevation of entry i's direction to the eye above the horizontal, radians.
double crownOverlapElevation(int i);

// The per-twig inputs the sums need: the prototype's cone union and twig overlap tables.
struct CrownOverlapInputs {
    const forest::TreeModel* tree = nullptr;
    std::array<float, kConeUnionEntries> coneUnion{};
    TwigOverlapTable twigOverlap{};
};

struct CrownOverlapSums {
    double unionArea = 0;     // the twigs' and wood's union resolved below the pixel, tree units^2
    double layeredArea = 0;   // level 2's sprites or level 3's strips at alpha scale s, and the wood, tree units^2
    double layeredSlope = 0;  // d layeredArea / d s
};
// One view (unit dirToEye, tree space), one level (2 or 3), pixel footprint pixelTree (tree
// units), alpha scale s.
// The defaults are the dense sampling the tests hold the table to.
CrownOverlapSums crownOverlapSums(const CrownOverlapInputs& in, int level, glm::dvec3 dirToEye, double pixelTree,
                                  double alphaScale, int samplesPerPixel = kCrownOverlapSamples,
                                  double unionCellOverR = kCrownOverlapUnionCell);

// How the table samples its sums: azimuths per elevation, the layered composite's samples per
// pixel side (half below a footprint of 2 R), the resolved union's cell over R, and Newton's
// iterations (from the previous footprint's scale) and relative tolerance.
struct CrownOverlapSampling {
    int azimuths = kCrownOverlapAzimuths;
    int samplesPerPixel = kCrownOverlapSamples;
    double unionCellOverR = kCrownOverlapUnionCell;
    int newtonIterations = 3;
    double tolerance = 0.0;
    bool mirror = false;    // the elevations below the horizontal copied from those above
    bool shiftGrid = false; // each azimuth's sample grid shifted by its own fraction of a step
    // Level 3's azimuth factor (kCrownOverlapAzimuthSamples more sums per elevation); false:
    // every azimuth cell holds the averaged scale.
    bool azimuthFactor = true;
};

// What NeedleTableCache::crownOverlap computes the table with on trees of
// kCrownOverlapCoarseTwigs twigs and more (docs/overlap.md, "Cost"): 3 azimuths, 2x2 samples
// per pixel (1 below a footprint of 2 R), the union on points R apart, Newton from the
// extrapolated scale to a 5 % step, the lower elevations mirrored, the grids shifted. One
// default-forest Scots pine took 87 s dense; the forest's six prototypes take 19.9 s this way
// (loaded 2 cores), within -2.1 ... +2.2 % of the dense brute-force sums on views not fitted
// (LodTreeErrorCpu.CoarseCrownOverlapTableOnUnfittedViews).
// No azimuth factor there: a crown of a thousand twigs and more is round enough (the default
// forest's Scots pine and spruce: level 3 within 0.68 / 0.45 % mean on unfitted views with it,
// 0.70 / 0.48 % without, with 16 samples; 0.87 / 0.46 % with 8), and the factor would double
// the table's time (docs/overlap.md, "Azimuth cells").
constexpr CrownOverlapSampling kCrownOverlapTableSampling{3, 2, 1.0, 4, 0.05, true, true, false};
// Below this many twigs a crown has too little to average the coarse grids' noise out (the
// 32-twig simple pine: entries 10 % off, its whole tree -5.2 % side on at levels 2 and 3) and
// the dense table costs under 2 s: those get CrownOverlapSampling{} but mirrored and shifted.
constexpr std::size_t kCrownOverlapCoarseTwigs = 1000;
// The sampling NeedleTableCache::crownOverlap uses for `tree`.
inline CrownOverlapSampling crownOverlapSamplingFor(const forest::TreeModel& tree) {
    if (tree.twigs.size() >= kCrownOverlapCoarseTwigs) return kCrownOverlapTableSampling;
    CrownOverlapSampling dense;
    dense.tolerance = kCrownOverlapTableSampling.tolerance;
    dense.mirror = dense.shiftGrid = true;
    return dense;
}

// The table (Newton on the scale: the layered area is smooth and increasing in s); all ones
// for a tree of fewer than two twigs (no crown to overlap).
CrownOverlapTable crownOverlapTable(const CrownOverlapInputs& in, const CrownOverlapSampling& sampling = {});

// The table read as glsl/lod/crown_overlap.glsl reads it: dirToEyeTree = the unit direction to
// the eye in tree space (its elevation and azimuth atan2(z, x)), pixelOverR = pixel footprint / R.
double crownOverlapScale(const CrownOverlapLevel& table, glm::dvec3 dirToEyeTree,
                         double pixelOverR);
// The direction to the eye at `elevationRad` and tree-space azimuth `azimuthRad` (the table's
// convention: x = cos e cos az, y = sin e, z = cos e sin az).
glm::dvec3 crownOverlapDirection(double elevationRad, double azimuthRad);

// One cone's union of projected needles per unit N r l at cos(phi_V), as lod_overlap.glsl's
// coneUnion() reads render::coneUnionTable.
double coneUnionAt(const std::array<float, kConeUnionEntries>& table, double cosPhiV);

} // namespace conifer::render
