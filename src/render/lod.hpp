#pragma once
// Level-of-detail choice per tree (seed §4.1.4) and frustum culling, without GL.
//
// Levels: 0 explicit needles (the reference), 1 needle strips (needle shader, seed §4.2.1),
// 2 needle cones (seed §4.2.2), 3 twigs (seed §4.2.3), 4 the whole tree (seed §4.1.3). With the
// eye distance d of a tree:
//   d < lim1 -> 1,   lim1 <= d < min(lim2, lim3) -> 2,   lim2 <= d < lim3 -> 3,   d >= lim3 -> 4,
// so lim3 below lim2 leaves level 3 no range (level 2 goes straight to level 4), and over a
// band of fadeBand * lim on the near side of each limit the two levels are cross-faded (weight
// of the farther level rising linearly from 0 to 1), so nothing pops.
//
// Default limits (a scene's lod.lim1 / lim2 > 0 override them), from what each level costs and
// how wrong it is at a pixel footprint (measured in tests/lod/test_lod_limits, docs/lod.md
// "Default limits"); a length s in world units is one pixel at d = s / pixelAngle:
//   lim1 = 2r / (kLevel1NeedlePixels pixelAngle): level 1 (a strip per needle, widened to a
//          pixel) only while a needle is at least 0.4 px wide. Level 1 is the more accurate at
//          every footprint measured, but its strips are widened to a pixel, so a sub-pixel
//          needle costs a pixel per pixel of its length: its fragments grow as 1 / width, while
//          level 2, whose cones of 3 px and more are drawn resolved (eye ray against the cone,
//          the needle shader at each hit), costs its cones' area once. Below about half a pixel
//          level 2 is both within the error target and the cheaper. (The cone used to be the
//          criterion, lim1 = 2R / pixelAngle: 16 strips of a pixel where one cone of 2.5 px
//          sufficed, 10x level 2's time on the default scene.)
//   lim2 = Lt / (kLevel3TwigPixels pixelAngle): level 3 once a twig (mean axis length Lt = n dh)
//          is under half a pixel. At a pixel (the first rule) level 3 was both slower and less
//          accurate than level 2 on the default scene (bench, 320x180: all trees at level 3
//          737 ms, tree PSNR 25.3 dB, signal +9.6 %; at level 2 376 ms, 26.3 dB, +0.2 %): its
//          twig light is per-vertex work, serial on llvmpipe, and the complex pine's "twigs" are
//          whole branches. Half a pixel keeps level 3 for far trees only (docs/lod.md).
// both times the tree's instance scale (which scales needles too), so the limits follow the
// image resolution and the field of view through pixelAngle.
#include <array>
#include <cstdint>
#include <vector>

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include "forest/tree.hpp"
#include "scene/scene.hpp"

namespace conifer::render {

constexpr int kLodLevelAuto = -1;

struct LodLimits {
    double lim1World = 0; // level 1 below, level 2 from here
    double lim2World = 0; // level 3 from here (none where lim3 <= lim2)
    double lim3World = 0; // level 4 (the whole tree, render/lod_tree.hpp) from here
};

// The two levels a tree is drawn at, and their weights (weightFar = 0: only `near`).
struct LodChoice {
    int nearLevel = 1;
    int farLevel = 1;
    float weightFar = 0; // in [0, 1]: the far level's share of the cross-fade
};

// Mean twig axis length of a tree (n dh averaged over its twigs), metres in tree space; 0
// for a tree without twigs.
double meanTwigLengthWorld(const forest::TreeModel& tree);

// Needle width in pixels below which level 2 replaces level 1 (lim1 above).
constexpr double kLevel1NeedlePixels = 0.4;
// Twig length in pixels below which level 3 replaces level 2 (lim2 above).
constexpr double kLevel3TwigPixels = 0.5;

// The default rule above for one prototype at instance scale 1.
LodLimits defaultLodLimits(const forest::TreeModel& tree, double pixelAngleRad);

// The scene's limits where given (> 0), the default rule elsewhere; lim2 >= lim1 and
// lim3 >= lim1 always (lim3 may be below lim2: level 2 then fades straight into level 4).
LodLimits resolveLodLimits(const scene::LodSettings& lod, const forest::TreeModel& tree,
                           double pixelAngleRad);

// One tree's limits: those the scene does not give (lod.lim*World <= 0) scale with the tree's
// instance scale (its needles, cones and twigs are scaled alike), lim2 and lim3 kept >= lim1;
// then all times the frame budget's factor lodScale. The CPU path, the sun's view and
// glsl/lod/cull_trees.comp (its double-precision port) do the same.
LodLimits treeLodLimits(const LodLimits& resolved, const scene::LodSettings& lod, double treeScale,
                        double lodScale);

// Level 4 (seed §4.1.3, the whole tree as one volume, render/lod_tree.hpp) is used where the
// tree is kLevel4TreePixels pixels across its largest extent or less,
//   lim3 = max(lim1, largest extent / (kLevel4TreePixels pixelAngle)),
// times the instance scale, as lim1 and lim2, and whatever lim2: where lim3 < lim2 level 2
// fades straight into level 4 (the paper's pines, whose "twigs" span whole branches: lim2 is
// 1-3 km, lim3 ~100 m at 960x540, and every far tree was ~1 300 cone sprites). Measured
// (tests/lod/test_lod_limits, LodLimitsTree; docs/lod.md "Where lim3 belongs"): at 24, 48, 96,
// 192 px the Scots pine's level 4 against level 3 at 8 spp and the simple pine's against
// level 0; levels 2-3 shade 11-1900 fragments per tree pixel against level 4's 2-5. The rule:
// level 4 where its error is at most kLevel4ErrorMargin above the better of the levels it
// replaces; it holds on both pines at 48 px and below, and fails on the Scots pine from 96 px
// on (one constant for every prototype: the strictest sets it). The margin is 0.15, not 0.1:
// at 24 px the march at one ray per pixel aliases (a 16-px tree's coverage moves -26…+16 %
// between sub-pixel shifts, tests/lod/test_lod_tree) and the reference, level 3 itself,
// favours level 3. It is 0.2 since the wood is drawn at its true coverage: on the Scots pine
// level 3's own one-sample error fell from 0.256 to 0.136 at 48 px (its wood no longer
// aliases) while level 4's, a volume without sub-pixel detail, stayed 0.26-0.28 (0.32 at 24
// px against levels 2-3's 0.16 / 0.15): the baseline moved, not level 4, and lim3 stays at 48
// px (an absolute error target per prototype is left, docs/lod.md). Level 4's clumping index
// is calibrated at lim3's pixel (level4PixelWorld, render/lod_tree.cpp); it was at 24 px, +13 %
// signal against level 3 at 48. It is 0.25 since level 3 draws its crown at the crown overlap
// table's coverage (render/crown_overlap.hpp) and level 4's Ω follows it: the Scots pine's level
// 4 against level 3 at 24 px went 0.322 -> 0.373 (signal -17.3 -> -19.2 %), at 48 px 0.277 ->
// 0.319, levels 2-3's 0.15 -> 0.16 (tests/lod/test_lod_limits); level 4 is still chosen only at
// lim3's 48 px and below. Since Ω is fitted on level 3's strips as drawn and on the twigs only
// (branch crownfit), 0.332 at 24 px (signal -11.9 %) and 0.283 at 48 px, levels 2-3's 0.163 /
// 0.144: the margin is 0.2 again. Left: an absolute, per-prototype error target.
// The density grid has kTreeVolumeGridCells cells along that extent, one per pixel at lim3
// (two at kTreeVolumeCells pixels): 24 cells blurred the optical depth of the complex pine's
// branches over two pixels and covered 6-10 % more than level 3.
constexpr int kTreeVolumeCells = 24;
constexpr int kTreeVolumeGridCells = 48;
constexpr double kLevel4TreePixels = 48;
constexpr double kLevel4ErrorMargin = 0.2;
double treeVolumeCellWorld(const forest::TreeModel& tree); // largest extent / kTreeVolumeCells
// Lim3's pixel in tree space: largest extent / kLevel4TreePixels (the tree's size at lim3).
double level4PixelWorld(const forest::TreeModel& tree);
double defaultLim3World(const forest::TreeModel& tree, double pixelAngleRad);

// Level choice at eye distance `distanceWorld` (fadeBand in [0, 1], a fraction of each limit).
LodChoice chooseLevel(double distanceWorld, const LodLimits& limits, double fadeBand);

// "auto" -> kLodLevelAuto, "0".."4" -> the level; anything else throws InputError(where, ...).
int parseLodLevel(const std::string& text, const std::string& where);

// The six planes of a view-projection's frustum (Gribb & Hartmann), each (n, d) with n unit
// and n.x + d >= 0 inside.
struct Frustum {
    std::array<glm::vec4, 6> planes;
};
Frustum frustumOf(const glm::mat4& viewProjection);
// False only when the sphere lies entirely outside one plane (conservative).
bool sphereInFrustum(const Frustum& f, glm::vec3 centreWorld, float radiusWorld);

// Index of the view-direction bucket nearest to unit `dir`, and the bucket directions:
// kOrderBuckets unit vectors (the 26 directions of a 3x3x3 cube's cells about its centre).
constexpr int kOrderBuckets = 26;
const std::array<glm::vec3, kOrderBuckets>& orderBucketDirections();
int orderBucket(glm::vec3 dir);

// The union of a needle cone's projected needles (seed §4.2.2), tabulated once per prototype
// for the cone level: entry i is for cos(phi_V) = -1 + 2 i / (kConeUnionEntries - 1), phi_V
// the angle between the cone axis and the direction to the eye, and holds
//   (area of the union of the N capped needles projected along V) / (N r l),
// averaged over the cone's roll. The sum of the needles' own areas in the same unit is
// 2 <s_v> + (pi r / l) <|c_v|> (seed Eq 5 with caps); the union is smaller where needles
// overlap: at the apex, and in side views, where needle theta and pi - theta project onto
// the same line (measured: the union is ~60 % of the sum there for N = 16, phi = 45 deg).
// Computed by exact scanlines through the projected needle outlines (each a convex hull of
// its two cap ellipses, 32-gons): `rows` scanlines over the cone's image.
constexpr int kConeUnionEntries = 33;
std::array<float, kConeUnionEntries> coneUnionTable(const forest::NeedleParams& needles, int rows = 512,
                                                    int rolls = 4);
// The same quantity for one view, one roll (tests): cos(phi_V), roll in radians.
double coneUnionArea(const forest::NeedleParams& needles, double cosPhiV, double rollRad, int rows);

// The overlap of a twig's needle cones with each other (seed §4.2.2-§4.2.3), tabulated once
// per prototype for levels 2 and 3, which draw a twig's cones (sprites) or its medium as
// independent layers. Needles of neighbouring cones cross near the twig axis, so a twig
// covers less than the sum of its cones' own unions (measured: 8 cones at dh = 2 pi R / N
// cover 66…92 % of 8 single cones with the view). Entry e = j * kTwigOverlapViews + i is for
// cos(phi_V) = -1 + 2 i / (kTwigOverlapViews - 1), phi_V the angle between the twig axis and
// the direction to the eye, and cone spacing dh = l * kTwigOverlapSpacing0 * 2^j. With A(k)
// the exact union of the first k cones of a twig (forest/twig.hpp: real spacing and
// golden-ratio azimuth offsets), roll-averaged, M_j = twigOverlapReach(j) the number of cones
// one cone's needles reach over (ceil(l cos phi / dh), at most kTwigOverlapMaxReach) and
// F_j = twigOverlapFar(M_j) = clamp(4 M_j, M_j + 4, kTwigOverlapMaxCones):
//   table[3 e]     = A(M_j) / A(1)
//   table[3 e + 1] = A(F_j) / A(1)
//   table[3 e + 2] = (A(F_j) - A(F_j - 4)) / (4 A(1))   (what each further cone adds)
// so a twig of n cones covers A(n) / A(1), piecewise linear in n through 1, M_j and F_j, and
// beyond F_j the last marginal (twigUnionFraction). F_j well past M_j matters near the twig
// axis, where the cones project onto each other over l / (dh s_v) cones, much more than M_j
// (with only A(M_j) and A(M_j + 4) the table was +21…41 % at |cos phi_V| = 0.95 on the pines'
// own twigs, and +42…62 % below the old first row dh/l = 0.05; tests/lod/test_lod_tree_error).
// All A(1 … F_j) come from one scanline pass (twigUnionCurve).
constexpr int kTwigOverlapViews = 17;
constexpr int kTwigOverlapSpacings = 7;
constexpr double kTwigOverlapSpacing0 = 0.025; // dh / l of the first spacing row
constexpr int kTwigOverlapMaxReach = 32;
constexpr int kTwigOverlapMaxCones = 48;
using TwigOverlapTable = std::array<float, 3 * kTwigOverlapViews * kTwigOverlapSpacings>;
int twigOverlapReach(const forest::NeedleParams& needles, int spacingRow);
int twigOverlapFar(int reach);
TwigOverlapTable twigOverlapTable(const forest::NeedleParams& needles, int rows = 128, int rolls = 2);
// The exact union of the first `coneCount` cones of a twig with cone spacing
// `spacingWorld`, projected along a view at cos(phi_V) to the twig axis, the twig rolled by
// `rollRad` about its axis; world units squared.
double twigUnionArea(const forest::NeedleParams& needles, int coneCount, double spacingWorld, double cosPhiV,
                     double rollRad, int rows);
// The same for every k = 0 … coneCount at once (element k: the union of the first k cones),
// from one scanline pass (`rows` over the whole twig's image).
std::vector<double> twigUnionCurve(const forest::NeedleParams& needles, int coneCount, double spacingWorld,
                                   double cosPhiV, double rollRad, int rows);
// The table read as the shaders read it (bilinear in cos(phi_V) and log2 of the spacing,
// clamped): the union of a twig of n cones over the sum of its cones' unions.
double twigUnionFraction(const TwigOverlapTable& table, const forest::NeedleParams& needles, int coneCount,
                         double spacingWorld, double cosPhiV);

// Level 1 draws each needle as a strip a pixel wide with alpha = its projected area over the
// strip's (glsl/lod/strip.vert), and a twig's strips are blended as independent layers: a
// sample under k strips gets 1 - prod(1 - alpha_i). The needles of one cone share their apex
// and those of neighbouring cones cross near the twig axis, below the pixel, so their true
// union covers less than that (measured +10 … +16 % on whole trees, docs/lod-accuracy.md).
// The strip overlap table holds, per needle width w = 2r / pixel (entry i at
// w = kStripOverlapWidth0 * 2^(i / 2)), the scale of every strip's alpha for which the
// strips' composite over the image equals the exact union of the explicit needles (exact
// scanlines, needlesUnionArea), both summed over views uniform on the sphere (cos(phi_V) to
// the twig axis) and rolls, for a twig of the prototype's cone count (at most
// kStripOverlapMaxCones) and spacing. The composite is point-sampled as the rasteriser does:
// a grid of samplesPerPixel^2 per pixel, each the product over the strips covering it.
constexpr int kStripOverlapWidths = 15;
constexpr double kStripOverlapWidth0 = 1.0 / 128.0; // needle width in pixels of entry 0; entry 14 is 1 px
constexpr int kStripOverlapMaxCones = 16;
using StripOverlapTable = std::array<float, kStripOverlapWidths>;
struct StripOverlapSums {
    double unionPixels = 0;     // the explicit needles' union, pixels
    double compositePixels = 0; // the strips' composite at the given alpha scale, pixels
};
// The sums over views and rolls for one needle width (tests, docs).
StripOverlapSums stripOverlapSums(const forest::NeedleParams& needles, int coneCount, double spacingWorld,
                                  double widthPixels, double alphaScale, int views = 8, int rolls = 2,
                                  int samplesPerPixel = 4);
// The alpha scale per width (bisection on stripOverlapSums' composite, which grows with the scale).
StripOverlapTable stripOverlapTable(const forest::NeedleParams& needles, int coneCount, double spacingWorld,
                                    int views = 8, int rolls = 2, int samplesPerPixel = 4);
// The table read as glsl/lod/lod_overlap.glsl reads it (linear in log2 w, clamped).
double stripOverlapScale(const StripOverlapTable& table, double widthPixels);

// Back-to-front order of points seen along view direction `dir` (from the eye into the
// scene): indices sorted by decreasing dot(point, dir) quantised to kBackToFrontBins bins over
// the points' depth range (rounded to the nearest bin), ties by index (deterministic). Points
// more than one bin width, (max - min depth) / (kBackToFrontBins - 1), apart are in exact order.
constexpr int kBackToFrontBins = 1 << 16;
void backToFrontOrder(const std::vector<glm::vec3>& points, glm::vec3 dir, std::uint32_t* order);
std::vector<std::uint32_t> backToFrontOrder(const std::vector<glm::vec3>& points, glm::vec3 dir);

} // namespace conifer::render
