#include "render/lod.hpp"

#include "core/error.hpp"
#include "forest/twig.hpp"

#include <algorithm>
#include <limits>
#include <cmath>
#include <glm/geometric.hpp>
#include <numbers>
#include <numeric>
#include <utility>

namespace conifer::render {

double meanTwigLengthWorld(const forest::TreeModel& tree) {
    if (tree.twigs.empty()) return 0;
    double sum = 0;
    for (const forest::TwigPlacement& t : tree.twigs)
        sum += t.coneCount * forest::twigConeSpacingWorld(tree.cone, t);
    return sum / static_cast<double>(tree.twigs.size());
}

LodLimits defaultLodLimits(const forest::TreeModel& tree, double pixelAngleRad) {
    const double pixel = std::max(pixelAngleRad, 1e-9);
    LodLimits l;
    // lim1 where a needle (width 2r) is kLevel1NeedlePixels wide, never beyond lim2 (below).
    l.lim1World = 2.0 * tree.cone.params.needleRadiusWorld / (kLevel1NeedlePixels * pixel);
    // A twig shorter than its cone is wide (no twig of cones to speak of): keep level 2 to
    // where the cone itself is a pixel.
    l.lim2World = std::max(meanTwigLengthWorld(tree), 2.0 * tree.cone.rimRadiusWorld) / (kLevel3TwigPixels * pixel);
    l.lim1World = std::min(l.lim1World, l.lim2World);
    return l;
}

LodLimits resolveLodLimits(const scene::LodSettings& lod, const forest::TreeModel& tree,
                           double pixelAngleRad) {
    LodLimits l = defaultLodLimits(tree, pixelAngleRad);
    if (lod.lim1World > 0) l.lim1World = lod.lim1World;
    if (lod.lim2World > 0) l.lim2World = lod.lim2World;
    l.lim2World = std::max(l.lim2World, l.lim1World);
    l.lim3World = lod.lim3World > 0 ? lod.lim3World : defaultLim3World(tree, pixelAngleRad);
    // Not clamped to lim2 (it was): where level 4 is within the error target and cheaper
    // before lim2 it replaces level 2 there (render/lod.hpp). Never before lim1.
    l.lim3World = std::max(l.lim3World, l.lim1World);
    return l;
}

LodLimits treeLodLimits(const LodLimits& resolved, const scene::LodSettings& lod, double treeScale,
                        double lodScale) {
    LodLimits l = resolved;
    if (!(lod.lim1World > 0)) l.lim1World *= treeScale;
    if (!(lod.lim2World > 0)) l.lim2World = std::max(l.lim2World * treeScale, l.lim1World);
    if (!(lod.lim3World > 0)) l.lim3World = std::max(l.lim3World * treeScale, l.lim1World);
    l.lim1World *= lodScale;
    l.lim2World *= lodScale;
    l.lim3World *= lodScale;
    return l;
}

double treeVolumeCellWorld(const forest::TreeModel& tree) {
    const glm::dvec3 e = tree.bounds.max - tree.bounds.min;
    return std::max({e.x, e.y, e.z, 1e-6}) / kTreeVolumeCells;
}

double level4PixelWorld(const forest::TreeModel& tree) {
    return treeVolumeCellWorld(tree) * kTreeVolumeCells / kLevel4TreePixels;
}

double defaultLim3World(const forest::TreeModel& tree, double pixelAngleRad) {
    // The tree kLevel4TreePixels across its largest extent (render/lod.hpp: measured).
    return level4PixelWorld(tree) / std::max(pixelAngleRad, 1e-9);
}

LodChoice chooseLevel(double d, const LodLimits& limits, double fadeBand) {
    const double band = std::clamp(fadeBand, 0.0, 1.0);
    // Level k is drawn on [end[k - 2], end[k - 1]) (end[-1] = 0): level 4 from lim3 (none
    // without lim3, as before level 4 existed), never before lim1; level 3 up to lim3, so lim3
    // below lim2 leaves it no range. A level whose range is empty is skipped, also by the fade.
    constexpr double kNone = std::numeric_limits<double>::infinity();
    const double lim3 = limits.lim3World > 0 ? std::max(limits.lim3World, limits.lim1World) : kNone;
    const double lim2 = std::min(std::max(limits.lim2World, limits.lim1World), lim3);
    const double end[4] = {limits.lim1World, lim2, lim3, kNone};
    int level = 1;
    while (level < 4 && d >= end[level - 1]) ++level;
    LodChoice c;
    c.nearLevel = c.farLevel = level;
    const double lim = end[level - 1];
    if (lim == kNone) return c;
    int next = level + 1;
    while (next < 4 && !(end[next - 1] > end[next - 2])) ++next;
    // The band [lim (1 - band), lim) on the near side of the level's end.
    const double start = lim * (1.0 - band);
    if (band > 0 && d > start) {
        c.farLevel = next;
        c.weightFar = static_cast<float>((d - start) / (lim - start));
    }
    if (c.weightFar == 0) c.farLevel = c.nearLevel;
    return c;
}

int parseLodLevel(const std::string& text, const std::string& where) {
    if (text == "auto") return kLodLevelAuto;
    if (text.size() == 1 && text[0] >= '0' && text[0] <= '4') return text[0] - '0';
    throw InputError(where, "expected auto, 0, 1, 2, 3 or 4, got '" + text + "'");
}

Frustum frustumOf(const glm::mat4& m) {
    // Rows of the matrix (glm is column-major: m[col][row]).
    auto row = [&](int r) { return glm::vec4(m[0][r], m[1][r], m[2][r], m[3][r]); };
    const glm::vec4 r0 = row(0), r1 = row(1), r2 = row(2), r3 = row(3);
    // Clip depth in [0, w] (glClipControl ZERO_TO_ONE; reversed Z swaps which is near).
    Frustum f{{r3 + r0, r3 - r0, r3 + r1, r3 - r1, r2, r3 - r2}};
    for (glm::vec4& p : f.planes) p /= glm::length(glm::vec3(p));
    return f;
}

bool sphereInFrustum(const Frustum& f, glm::vec3 c, float radius) {
    for (const glm::vec4& p : f.planes)
        if (glm::dot(glm::vec3(p), c) + p.w < -radius) return false;
    return true;
}

const std::array<glm::vec3, kOrderBuckets>& orderBucketDirections() {
    static const std::array<glm::vec3, kOrderBuckets> dirs = [] {
        std::array<glm::vec3, kOrderBuckets> d{};
        int k = 0;
        for (int x = -1; x <= 1; ++x)
            for (int y = -1; y <= 1; ++y)
                for (int z = -1; z <= 1; ++z)
                    if (x || y || z) d[k++] = glm::normalize(glm::vec3(x, y, z));
        return d;
    }();
    return dirs;
}

int orderBucket(glm::vec3 dir) {
    const auto& dirs = orderBucketDirections();
    int best = 0;
    float bestDot = -2;
    for (int i = 0; i < kOrderBuckets; ++i) {
        const float d = glm::dot(dirs[i], dir);
        if (d > bestDot) {
            bestDot = d;
            best = i;
        }
    }
    return best;
}

namespace {

// Area of the union of capped needles (each a cylinder of radius r from base along
// direction, length l) projected on the image plane spanned by the unit vectors sx, sy:
// exact scanlines through the projected outlines (`rows` rows over the union's image).
// With `group` (one non-decreasing index per needle, e.g. its cone) and `byGroup` (its size
// the number of groups), byGroup[g] also receives the area covered by group g and by no lower
// group: the union of groups 0 .. k-1 is then the sum of byGroup[0 .. k-1], every k from one
// pass (each row's spans are added in group order to a set of disjoint covered intervals).
double needlesUnionArea(const std::vector<forest::Needle>& needles, glm::dvec3 sx, glm::dvec3 sy, int rows,
                        const std::vector<int>* group = nullptr, std::vector<double>* byGroup = nullptr) {
    if (needles.empty()) return 0;
    const double r = needles.front().radiusWorld, l = needles.front().lengthWorld;
    // Points per cap ellipse; the polygon's radius is the mean of the inscribed and the
    // circumscribed one, so its width is within 0.25 % of 2r in every direction.
    constexpr int kOutline = 32;
    const double rOutline = r * 2.0 / (1.0 + std::cos(std::numbers::pi / kOutline));
    struct Outline { std::vector<glm::dvec2> pts; double yMin, yMax; int group; };
    std::vector<Outline> shapes;
    double yLo = 1e30, yHi = -1e30;
    shapes.reserve(needles.size());
    for (std::size_t index = 0; index < needles.size(); ++index) {
        const forest::Needle& needle = needles[index];
        const glm::dvec3 a = needle.direction, base = needle.base;
        // Cap ellipse: the cap disc (radius r, normal a) projected; any orthonormal u, w ⟂ a.
        const glm::dvec3 h = std::abs(a.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
        const glm::dvec3 u = glm::normalize(glm::cross(a, h)), w = glm::cross(a, u);
        Outline o;
        o.group = group ? (*group)[index] : 0;
        for (int end = 0; end < 2; ++end)
            for (int k = 0; k < kOutline; ++k) {
                const double t = 2.0 * std::numbers::pi * k / kOutline;
                const glm::dvec3 p = base + (end ? l : 0.0) * a + rOutline * (std::cos(t) * u + std::sin(t) * w);
                o.pts.push_back({glm::dot(p, sx), glm::dot(p, sy)});
            }
        // Convex hull (monotone chain) of the two ellipses: the projected capped cylinder.
        std::sort(o.pts.begin(), o.pts.end(), [](const glm::dvec2& p, const glm::dvec2& q) {
            return p.x != q.x ? p.x < q.x : p.y < q.y;
        });
        std::vector<glm::dvec2> hull(2 * o.pts.size());
        std::size_t k = 0;
        auto cross2 = [](glm::dvec2 o2, glm::dvec2 a2, glm::dvec2 b2) {
            return (a2.x - o2.x) * (b2.y - o2.y) - (a2.y - o2.y) * (b2.x - o2.x);
        };
        for (std::size_t i = 0; i < o.pts.size(); ++i) {
            while (k >= 2 && cross2(hull[k - 2], hull[k - 1], o.pts[i]) <= 0) --k;
            hull[k++] = o.pts[i];
        }
        for (std::size_t i = o.pts.size() - 1, t = k + 1; i-- > 0;) {
            while (k >= t && cross2(hull[k - 2], hull[k - 1], o.pts[i]) <= 0) --k;
            hull[k++] = o.pts[i];
        }
        hull.resize(k - 1);
        o.pts = hull;
        o.yMin = 1e30;
        o.yMax = -1e30;
        for (const glm::dvec2& p : o.pts) {
            o.yMin = std::min(o.yMin, p.y);
            o.yMax = std::max(o.yMax, p.y);
        }
        yLo = std::min(yLo, o.yMin);
        yHi = std::max(yHi, o.yMax);
        shapes.push_back(std::move(o));
    }
    // Scanlines at row centres: each convex outline cuts a row in one interval; the union's
    // length per row is the merged intervals' length.
    const double dy = (yHi - yLo) / rows;
    double area = 0;
    std::vector<std::pair<double, double>> spans;
    std::vector<std::pair<double, double>> covered, merged; // disjoint, sorted (groups only)
    for (int row = 0; row < rows; ++row) {
        const double y = yLo + (row + 0.5) * dy;
        spans.clear();
        covered.clear();
        for (const Outline& o : shapes) {
            if (y < o.yMin || y > o.yMax) continue;
            double x0 = 1e30, x1 = -1e30;
            for (std::size_t i = 0; i < o.pts.size(); ++i) {
                const glm::dvec2 p = o.pts[i], q = o.pts[(i + 1) % o.pts.size()];
                if ((p.y - y) * (q.y - y) > 0 || p.y == q.y) continue;
                const double x = p.x + (q.x - p.x) * (y - p.y) / (q.y - p.y);
                x0 = std::min(x0, x);
                x1 = std::max(x1, x);
            }
            if (!(x1 > x0)) continue;
            spans.emplace_back(x0, x1);
            if (byGroup) {
                // The part of [x0, x1] not yet covered by this or a lower group (shapes come
                // in group order), then [x0, x1] merged into the covered set.
                double inside = 0, lo = x0, hi = x1;
                merged.clear();
                std::size_t k = 0;
                while (k < covered.size() && covered[k].second < x0) merged.push_back(covered[k++]);
                for (; k < covered.size() && covered[k].first <= x1; ++k) {
                    inside += std::min(covered[k].second, x1) - std::max(covered[k].first, x0);
                    lo = std::min(lo, covered[k].first);
                    hi = std::max(hi, covered[k].second);
                }
                merged.emplace_back(lo, hi);
                for (; k < covered.size(); ++k) merged.push_back(covered[k]);
                covered.swap(merged);
                (*byGroup)[static_cast<std::size_t>(o.group)] += (x1 - x0 - inside) * dy;
            }
        }
        std::sort(spans.begin(), spans.end());
        double end = -1e30;
        for (const auto& [a, b] : spans) {
            if (b <= end) continue;
            area += (b - std::max(a, end)) * dy;
            end = b;
        }
    }
    return area;
}

} // namespace

double coneUnionArea(const forest::NeedleParams& np, double cosPhiV, double roll, int rows) {
    const int n = np.needlesPerCone;
    const double phi = np.needleAngleRad;
    const double c = std::clamp(cosPhiV, -1.0, 1.0), s = std::sqrt(std::max(0.0, 1.0 - c * c));
    // Cone frame: axis z, V = (s, 0, c). Screen basis: x = (0, 1, 0), y = (c, 0, -s).
    std::vector<forest::Needle> needles;
    for (int j = 0; j < n; ++j) {
        const double theta = 2.0 * std::numbers::pi * j / n + roll;
        needles.push_back({glm::dvec3(0.0),
                           glm::dvec3(std::sin(phi) * std::cos(theta), std::sin(phi) * std::sin(theta), std::cos(phi)),
                           np.needleLengthWorld, np.needleRadiusWorld});
    }
    return needlesUnionArea(needles, glm::dvec3(0, 1, 0), glm::dvec3(c, 0, -s), rows);
}

std::array<float, kConeUnionEntries> coneUnionTable(const forest::NeedleParams& np, int rows, int rolls) {
    std::array<float, kConeUnionEntries> t{};
    const double unit = np.needlesPerCone * np.needleRadiusWorld * np.needleLengthWorld;
    for (int i = 0; i < kConeUnionEntries; ++i) {
        const double c = -1.0 + 2.0 * i / (kConeUnionEntries - 1);
        double sum = 0;
        // Rolls spread over one needle spacing: the cone repeats with period 2 pi / N.
        for (int k = 0; k < rolls; ++k)
            sum += coneUnionArea(np, c, (k + 0.5) / rolls * 2.0 * std::numbers::pi / np.needlesPerCone, rows);
        t[i] = static_cast<float>(sum / rolls / unit);
    }
    return t;
}

namespace {

// The needles of a twig of `coneCount` cones in coneUnionArea's frame: axis z (V = (s, 0, c)),
// the azimuth reference turned by `roll`.
std::vector<forest::Needle> twigFrameNeedles(const forest::NeedleParams& np, int coneCount, double spacingWorld,
                                             double roll) {
    const forest::NeedleCone cone = forest::deriveNeedleCone(np, "twig overlap");
    forest::TwigPlacement twig;
    twig.axis = glm::dvec3(0, 0, 1);
    twig.reference = glm::dvec3(std::cos(roll), std::sin(roll), 0);
    twig.coneCount = coneCount;
    twig.coneSpacingWorld = spacingWorld;
    return forest::twigNeedles(cone, twig);
}

} // namespace

double twigUnionArea(const forest::NeedleParams& np, int coneCount, double spacingWorld, double cosPhiV,
                     double roll, int rows) {
    const double c = std::clamp(cosPhiV, -1.0, 1.0), s = std::sqrt(std::max(0.0, 1.0 - c * c));
    return needlesUnionArea(twigFrameNeedles(np, coneCount, spacingWorld, roll), glm::dvec3(0, 1, 0),
                            glm::dvec3(c, 0, -s), rows);
}

std::vector<double> twigUnionCurve(const forest::NeedleParams& np, int coneCount, double spacingWorld, double cosPhiV,
                                   double roll, int rows) {
    const double c = std::clamp(cosPhiV, -1.0, 1.0), s = std::sqrt(std::max(0.0, 1.0 - c * c));
    const std::vector<forest::Needle> needles = twigFrameNeedles(np, coneCount, spacingWorld, roll);
    std::vector<int> group(needles.size());
    for (std::size_t i = 0; i < needles.size(); ++i) group[i] = static_cast<int>(i) / np.needlesPerCone;
    std::vector<double> byCone(static_cast<std::size_t>(coneCount), 0.0);
    needlesUnionArea(needles, glm::dvec3(0, 1, 0), glm::dvec3(c, 0, -s), rows, &group, &byCone);
    std::vector<double> curve(static_cast<std::size_t>(coneCount) + 1, 0.0);
    for (int k = 0; k < coneCount; ++k) curve[static_cast<std::size_t>(k) + 1] = curve[static_cast<std::size_t>(k)] + byCone[static_cast<std::size_t>(k)];
    return curve;
}

int twigOverlapReach(const forest::NeedleParams& np, int spacingRow) {
    const double dhOverL = kTwigOverlapSpacing0 * std::exp2(spacingRow);
    return std::clamp(static_cast<int>(std::ceil(std::cos(np.needleAngleRad) / dhOverL - 1e-9)), 1, kTwigOverlapMaxReach);
}

int twigOverlapFar(int reach) { return std::clamp(4 * reach, reach + 4, kTwigOverlapMaxCones); }

TwigOverlapTable twigOverlapTable(const forest::NeedleParams& np, int rows, int rolls) {
    TwigOverlapTable t{};
    for (int j = 0; j < kTwigOverlapSpacings; ++j) {
        const double dhOverL = kTwigOverlapSpacing0 * std::exp2(j), dh = np.needleLengthWorld * dhOverL;
        const int m = twigOverlapReach(np, j), far = twigOverlapFar(m);
        // The scanlines cover the whole twig of `far` cones: half as many rows per needle
        // length as `rows` gives one cone (measured: the table within 3 % of 512-row unions).
        const int twigRows = static_cast<int>(std::ceil(0.5 * rows * (1.0 + far * dhOverL)));
        // Seen from -V the orthographic image is the mirror of the one from V: the entries of
        // cos(phi_V) < 0 are those of -cos(phi_V).
        for (int i = kTwigOverlapViews / 2; i < kTwigOverlapViews; ++i) {
            const double c = -1.0 + 2.0 * i / (kTwigOverlapViews - 1);
            double one = 0, first = 0, atFar = 0, beforeFar = 0;
            for (int k = 0; k < rolls; ++k) {
                // Rolls over one needle spacing (one cone repeats with period 2 pi / N).
                const double roll = (k + 0.5) / rolls * 2.0 * std::numbers::pi / np.needlesPerCone;
                const std::vector<double> a = twigUnionCurve(np, far, dh, c, roll, twigRows);
                one += a[1];
                first += a[static_cast<std::size_t>(m)];
                atFar += a[static_cast<std::size_t>(far)];
                beforeFar += a[static_cast<std::size_t>(far - 4)];
            }
            for (const int view : {i, kTwigOverlapViews - 1 - i}) {
                const int e = j * kTwigOverlapViews + view;
                t[3 * e] = static_cast<float>(std::clamp(first / one, 1.0, double(m)));
                t[3 * e + 1] = static_cast<float>(std::clamp(atFar / one, double(t[3 * e]), double(far)));
                t[3 * e + 2] = static_cast<float>(std::clamp((atFar - beforeFar) / (4.0 * one), 0.0, 1.0));
            }
        }
    }
    return t;
}

double twigUnionFraction(const TwigOverlapTable& t, const forest::NeedleParams& np, int n, double spacingWorld,
                         double cosPhiV) {
    // The same reads as glsl/lod/lod_overlap.glsl: linear in cos(phi_V) within each spacing
    // row, the row's A(n) / A(1) (piecewise linear through 1, M, F, then F's marginal), then
    // linear in log2(dh) between the two rows.
    const double x = std::clamp(0.5 * (cosPhiV + 1.0), 0.0, 1.0) * (kTwigOverlapViews - 1);
    const double y = std::clamp(std::log2(std::max(spacingWorld, 1e-30) / (np.needleLengthWorld * kTwigOverlapSpacing0)),
                                0.0, kTwigOverlapSpacings - 1.0);
    const int i = std::min(static_cast<int>(x), kTwigOverlapViews - 2), j = std::min(static_cast<int>(y), kTwigOverlapSpacings - 2);
    const double fx = x - i, fy = y - j;
    const int cones = std::max(n, 1);
    auto unionOfRow = [&](int row) {
        const int e = row * kTwigOverlapViews + i;
        const double first = (1 - fx) * t[3 * e] + fx * t[3 * e + 3];
        const double atFar = (1 - fx) * t[3 * e + 1] + fx * t[3 * e + 4];
        const double more = (1 - fx) * t[3 * e + 2] + fx * t[3 * e + 5];
        const int m = twigOverlapReach(np, row), far = twigOverlapFar(m);
        if (cones >= far) return atFar + (cones - far) * more;
        if (cones >= m) return first + (cones - m) * (atFar - first) / (far - m);
        return m > 1 ? 1.0 + (cones - 1) * (first - 1.0) / (m - 1) : 1.0;
    };
    return ((1 - fy) * unionOfRow(j) + fy * unionOfRow(j + 1)) / cones;
}

namespace {

// One view of the strip overlap measure: a twig's needles projected along V (screen
// coordinates in world units), their exact union, and each needle's strip as strip.vert
// builds it for a given pixel size.
struct StripView {
    struct Projected { glm::dvec2 p0, p1; double sv, projectedArea; };
    std::vector<Projected> needles;
    double unionWorld = 0;
    glm::dvec2 lo{1e30}, hi{-1e30};
};

std::vector<StripView> stripViews(const forest::NeedleParams& np, int coneCount, double spacingWorld, int views,
                                  int rolls) {
    const int cones = std::clamp(coneCount, 1, kStripOverlapMaxCones);
    const double r = np.needleRadiusWorld, l = np.needleLengthWorld;
    std::vector<StripView> out;
    for (int v = 0; v < views; ++v) {
        // cos(phi_V) uniform in [0, 1] is uniform over the sphere; -V is the mirror image.
        const double c = (v + 0.5) / views, s = std::sqrt(1.0 - c * c);
        const glm::dvec3 V(s, 0, c), sx(0, 1, 0), sy(c, 0, -s);
        for (int k = 0; k < rolls; ++k) {
            const double roll = (k + 0.5) / rolls * 2.0 * std::numbers::pi / np.needlesPerCone;
            const std::vector<forest::Needle> needles = twigFrameNeedles(np, cones, spacingWorld, roll);
            StripView view;
            const int rows = static_cast<int>(std::ceil(128.0 * (1.0 + cones * spacingWorld / l)));
            view.unionWorld = needlesUnionArea(needles, sx, sy, rows);
            for (const forest::Needle& n : needles) {
                const glm::dvec3 a = n.direction;
                StripView::Projected p;
                p.p0 = {glm::dot(n.base, sx), glm::dot(n.base, sy)};
                p.p1 = {glm::dot(n.tip(), sx), glm::dot(n.tip(), sy)};
                p.sv = glm::length(glm::cross(a, V));
                // seed Eq 5 with caps (needleProjectedArea in glsl/lib/needle.glsl).
                p.projectedArea = 2.0 * r * l * p.sv + std::numbers::pi * r * r * std::abs(glm::dot(a, V));
                view.lo = glm::min(view.lo, glm::min(p.p0, p.p1));
                view.hi = glm::max(view.hi, glm::max(p.p0, p.p1));
                view.needles.push_back(p);
            }
            out.push_back(std::move(view));
        }
    }
    return out;
}

// The strips' composite over one view, pixels, at needle width w (pixel = 2r / w) and alpha
// scale `scale`: each strip as glsl/lod/strip.vert draws it (half-width max(r, pixel / 2),
// both ends extended by the half-width, alpha = projected area / strip area), blended on a
// sample grid of `spp` x `spp` per pixel as independent layers.
double stripComposite(const StripView& view, double r, double l, double widthPixels, double scale, int spp,
                      std::vector<float>& transmittance) {
    const double pixel = 2.0 * r / widthPixels, h = pixel / spp;
    const double hw = std::max(r, 0.5 * pixel), ext = hw;
    const glm::dvec2 origin = view.lo - glm::dvec2(2.0 * hw);
    const int nx = static_cast<int>(std::ceil((view.hi.x - view.lo.x + 4.0 * hw) / h)) + 1;
    const int ny = static_cast<int>(std::ceil((view.hi.y - view.lo.y + 4.0 * hw) / h)) + 1;
    transmittance.assign(static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny), 1.0f);
    for (const StripView::Projected& p : view.needles) {
        glm::dvec2 along = p.p1 - p.p0;
        const double len = glm::length(along);
        along = len > 1e-12 * l ? along / len : glm::dvec2(1, 0);
        const glm::dvec2 across(-along.y, along.x);
        const double stripArea = 2.0 * hw * (l * p.sv + 2.0 * ext);
        const float keep = static_cast<float>(1.0 - std::min(1.0, scale * std::min(1.0, p.projectedArea / stripArea)));
        const glm::dvec2 a0 = p.p0 - ext * along, a1 = p.p1 + ext * along;
        const glm::dvec2 corner[4] = {a0 - hw * across, a1 - hw * across, a1 + hw * across, a0 + hw * across};
        double yMin = 1e30, yMax = -1e30;
        for (const glm::dvec2& q : corner) {
            yMin = std::min(yMin, q.y);
            yMax = std::max(yMax, q.y);
        }
        const int j0 = std::max(0, static_cast<int>(std::ceil((yMin - origin.y) / h - 0.5)));
        const int j1 = std::min(ny - 1, static_cast<int>(std::floor((yMax - origin.y) / h - 0.5)));
        for (int j = j0; j <= j1; ++j) {
            const double y = origin.y + (j + 0.5) * h;
            double x0 = 1e30, x1 = -1e30;
            for (int e = 0; e < 4; ++e) {
                const glm::dvec2 u = corner[e], w = corner[(e + 1) % 4];
                if ((u.y - y) * (w.y - y) > 0 || u.y == w.y) continue;
                const double x = u.x + (w.x - u.x) * (y - u.y) / (w.y - u.y);
                x0 = std::min(x0, x);
                x1 = std::max(x1, x);
            }
            const int i0 = std::max(0, static_cast<int>(std::ceil((x0 - origin.x) / h - 0.5)));
            const int i1 = std::min(nx - 1, static_cast<int>(std::floor((x1 - origin.x) / h - 0.5)));
            float* row = transmittance.data() + static_cast<std::size_t>(j) * static_cast<std::size_t>(nx);
            for (int i = i0; i <= i1; ++i) row[i] *= keep;
        }
    }
    double covered = 0;
    for (const float t : transmittance) covered += 1.0 - t;
    return covered / (static_cast<double>(spp) * spp);
}

} // namespace

StripOverlapSums stripOverlapSums(const forest::NeedleParams& np, int coneCount, double spacingWorld,
                                  double widthPixels, double alphaScale, int views, int rolls, int spp) {
    const double pixel = 2.0 * np.needleRadiusWorld / widthPixels;
    StripOverlapSums sums;
    std::vector<float> buffer;
    for (const StripView& v : stripViews(np, coneCount, spacingWorld, views, rolls)) {
        sums.unionPixels += v.unionWorld / (pixel * pixel);
        sums.compositePixels +=
            stripComposite(v, np.needleRadiusWorld, np.needleLengthWorld, widthPixels, alphaScale, spp, buffer);
    }
    return sums;
}

StripOverlapTable stripOverlapTable(const forest::NeedleParams& np, int coneCount, double spacingWorld, int views,
                                    int rolls, int spp) {
    const std::vector<StripView> all = stripViews(np, coneCount, spacingWorld, views, rolls);
    double unionWorld = 0;
    for (const StripView& v : all) unionWorld += v.unionWorld;
    StripOverlapTable t{};
    std::vector<float> buffer;
    for (int i = 0; i < kStripOverlapWidths; ++i) {
        const double w = kStripOverlapWidth0 * std::exp2(0.5 * i), pixel = 2.0 * np.needleRadiusWorld / w;
        const double target = unionWorld / (pixel * pixel);
        // From a quarter-pixel needle on, the strips barely overlap more than the needles
        // (the scale is within 1 % of 1) and their images are large: half the sampling
        // density there halves the table's start-up cost (1.5 -> 0.8 s for the simple pine's
        // twig, loaded machine; then cached on disk, render/table_cache.hpp).
        const int samples = w > 0.2 ? std::max(2, spp / 2) : spp;
        auto composite = [&](double scale) {
            double sum = 0;
            for (const StripView& v : all)
                sum += stripComposite(v, np.needleRadiusWorld, np.needleLengthWorld, w, scale, samples, buffer);
            return sum;
        };
        // The composite grows with the scale; above 1 (strips covering less than the union)
        // up to 2.
        double lo = 0.0, hi = 2.0;
        for (int it = 0; it < 12; ++it) {
            const double mid = 0.5 * (lo + hi);
            (composite(mid) < target ? lo : hi) = mid;
        }
        t[static_cast<std::size_t>(i)] = static_cast<float>(0.5 * (lo + hi));
    }
    return t;
}

double stripOverlapScale(const StripOverlapTable& t, double widthPixels) {
    const double x = std::clamp(2.0 * std::log2(std::max(widthPixels, 1e-30) / kStripOverlapWidth0), 0.0,
                                kStripOverlapWidths - 1.0);
    const int i = std::min(static_cast<int>(x), kStripOverlapWidths - 2);
    return (1 - (x - i)) * t[static_cast<std::size_t>(i)] + (x - i) * t[static_cast<std::size_t>(i) + 1];
}

void backToFrontOrder(const std::vector<glm::vec3>& points, glm::vec3 dir, std::uint32_t* order) {
    // One counting sort of the depths quantised to kBackToFrontBins over the items' depth range:
    // linear time, one pass over the items and one scatter. The 26 orders of a mature spruce's
    // 10^6 needles took ~2/3 of the start-up with std::stable_sort (docs/species.md, Start-up);
    // the strips blend in this order, and two items closer in depth than a bin (0.5 mm over a
    // 30 m tree) are seldom both under one pixel at different depths that matter.
    const std::size_t n = points.size();
    if (n == 0) return;
    std::vector<float> depth(n);
    float lo = std::numeric_limits<float>::max(), hi = std::numeric_limits<float>::lowest();
    for (std::size_t i = 0; i < n; ++i) {
        depth[i] = glm::dot(points[i], dir);
        lo = std::min(lo, depth[i]);
        hi = std::max(hi, depth[i]);
    }
    // Bin 0 holds the farthest (largest depth); bins ascend towards the eye.
    const double scale = hi > lo ? (kBackToFrontBins - 1) / (static_cast<double>(hi) - lo) : 0.0;
    std::vector<std::uint16_t> bin(n);
    std::vector<std::uint32_t> start(kBackToFrontBins + 1, 0);
    for (std::size_t i = 0; i < n; ++i) {
        const double q = (static_cast<double>(hi) - depth[i]) * scale;
        bin[i] = static_cast<std::uint16_t>(q >= 0 ? std::min(q + 0.5, kBackToFrontBins - 1.0) : 0.0);
        ++start[bin[i] + 1];
    }
    for (int k = 0; k < kBackToFrontBins; ++k) start[k + 1] += start[k];
    for (std::size_t i = 0; i < n; ++i) order[start[bin[i]]++] = static_cast<std::uint32_t>(i);
}

std::vector<std::uint32_t> backToFrontOrder(const std::vector<glm::vec3>& points, glm::vec3 dir) {
    std::vector<std::uint32_t> order(points.size());
    backToFrontOrder(points, dir, order.data());
    return order;
}

} // namespace conifer::render
