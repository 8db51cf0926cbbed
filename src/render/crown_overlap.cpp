#include "render/crown_overlap.hpp"

#include "forest/twig.hpp"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <thread>
#include <utility>
#include <vector>

#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <glm/vec2.hpp>

namespace conifer::render {

namespace {

constexpr double kPi = 3.14159265358979323846;

// An oriented rectangle in the image plane: points o + a u + b w (w = u turned by 90 degrees)
// with a in [a0, a1], b in [b0, b1]; `cap` > 0 rounds its two ends by half-ellipses of
// semi-axes |b| range / 2 across and `cap` along (a cylinder's silhouette).
struct ImageItem {
    glm::dvec2 o, u;
    double a0, a1, b0, b1, cap;
    double alpha;
    bool scaled = true; // false: wood, whose alpha the crown scale leaves alone
};

// Image-plane frame for the view: e1 horizontal, e2 = dir x e1 (a camera with up = +Y, so
// that the sprites' squares are aligned with its pixel grid as in cone_point.vert).
void imageFrame(glm::dvec3 d, glm::dvec3& e1, glm::dvec3& e2) {
    glm::dvec3 up(0, 1, 0);
    if (std::abs(d.y) > 0.999) up = glm::dvec3(0, 0, 1);
    e1 = glm::normalize(glm::cross(up, d));
    e2 = glm::cross(d, e1);
}

bool inside(const ImageItem& it, glm::dvec2 q) {
    const glm::dvec2 r = q - it.o;
    const double a = glm::dot(r, it.u), b = it.u.x * r.y - it.u.y * r.x;
    if (b < it.b0 || b > it.b1) return false;
    if (it.cap <= 0) return a >= it.a0 && a <= it.a1;
    const double half = 0.5 * (it.b1 - it.b0), t = (b - 0.5 * (it.b0 + it.b1)) / half;
    const double e = it.cap * std::sqrt(std::max(0.0, 1.0 - t * t));
    return a >= it.a0 - e && a <= it.a1 + e;
}

// The item's bounding box in the image plane.
void bounds(const ImageItem& it, glm::dvec2& lo, glm::dvec2& hi) {
    const glm::dvec2 w(-it.u.y, it.u.x);
    lo = glm::dvec2(1e300), hi = glm::dvec2(-1e300);
    for (double a : {it.a0 - it.cap, it.a1 + it.cap})
        for (double b : {it.b0, it.b1}) {
            const glm::dvec2 p = it.o + a * it.u + b * w;
            lo = glm::min(lo, p);
            hi = glm::max(hi, p);
        }
}

// Calls f(index) for every point of the grid origin + (i + 1/2) step that lies in the item,
// row by row over the interval where the row crosses the item's rectangle (its two slabs, the
// caps' reach included); only capped items test their points (inside()).
template <class F>
void rasterise(const ImageItem& it, glm::dvec2 origin, double step, int width, int height, F&& f) {
    if (it.cap <= 0 && it.u.x == 1.0 && it.u.y == 0.0) { // an axis-aligned square (level 2's sprites)
        const glm::dvec2 p0 = (it.o + glm::dvec2(it.a0, it.b0) - origin) / step - 0.5;
        const glm::dvec2 p1 = (it.o + glm::dvec2(it.a1, it.b1) - origin) / step - 0.5;
        const int x0 = std::max(0, static_cast<int>(std::ceil(p0.x))), x1 = std::min(width - 1, static_cast<int>(std::floor(p1.x)));
        const int y0 = std::max(0, static_cast<int>(std::ceil(p0.y))), y1 = std::min(height - 1, static_cast<int>(std::floor(p1.y)));
        for (int y = y0; y <= y1; ++y)
            for (int x = x0; x <= x1; ++x) f(static_cast<std::size_t>(y) * width + x);
        return;
    }
    glm::dvec2 lo, hi;
    bounds(it, lo, hi);
    const int y0 = std::max(0, static_cast<int>(std::floor((lo.y - origin.y) / step - 0.5)));
    const int y1 = std::min(height - 1, static_cast<int>(std::ceil((hi.y - origin.y) / step - 0.5)));
    const int xb0 = std::max(0, static_cast<int>(std::floor((lo.x - origin.x) / step - 0.5)));
    const int xb1 = std::min(width - 1, static_cast<int>(std::ceil((hi.x - origin.x) / step - 0.5)));
    // a = u.(q - o) and b = u x (q - o), linear in the point's x along a row.
    const double A0 = it.a0 - it.cap, A1 = it.a1 + it.cap;
    for (int y = y0; y <= y1; ++y) {
        const double qy = origin.y + step * (y + 0.5) - it.o.y;
        double xlo = -1e300, xhi = 1e300; // q.x - o.x
        auto slab = [&](double c, double d, double lo_, double hi_) { // lo_ <= c X + d <= hi_
            if (std::abs(c) < 1e-12) {
                if (d < lo_ || d > hi_) xlo = 1e300;
                return;
            }
            double e0 = (lo_ - d) / c, e1 = (hi_ - d) / c;
            if (e0 > e1) std::swap(e0, e1);
            xlo = std::max(xlo, e0);
            xhi = std::min(xhi, e1);
        };
        slab(it.u.x, it.u.y * qy, A0, A1);
        slab(-it.u.y, it.u.x * qy, it.b0, it.b1);
        if (!(xlo <= xhi)) continue;
        // Without caps the interval is the item's row (to rounding, on its edges only).
        const int x0 = std::max(xb0, static_cast<int>(std::ceil((xlo + it.o.x - origin.x) / step - 0.5)));
        const int x1 = std::min(xb1, static_cast<int>(std::floor((xhi + it.o.x - origin.x) / step - 0.5)));
        const std::size_t row = static_cast<std::size_t>(y) * width;
        for (int x = x0; x <= x1; ++x) {
            if (it.cap > 0 && !inside(it, origin + step * glm::dvec2(x + 0.5, y + 0.5))) continue;
            f(row + x);
        }
    }
}

glm::dvec2 project(glm::dvec3 p, glm::dvec3 e1, glm::dvec3 e2) { return {glm::dot(p, e1), glm::dot(p, e2)}; }

// The twig's true union seen along d (tree units^2): n cones' unions times the twig overlap,
// as lod/twig_light.glsl's lodTwigUnionGain and cone_point.vert take it.
double twigUnion(const CrownOverlapInputs& in, const forest::TwigPlacement& t, glm::dvec3 d) {
    const forest::NeedleParams& np = in.tree->cone.params;
    const double dh = forest::twigConeSpacingWorld(in.tree->cone, t), cv = glm::dot(d, t.axis);
    return twigUnionFraction(in.twigOverlap, np, t.coneCount, dh, cv) * t.coneCount * coneUnionAt(in.coneUnion, cv) *
           np.needlesPerCone * np.needleRadiusWorld * np.needleLengthWorld;
}

// Sum over the cells of 1 - prod(1 - rho) of every twig's uniform medium over its silhouette.
double resolvedUnion(const CrownOverlapInputs& in, glm::dvec3 d, double cellOverR) {
    const forest::TreeModel& m = *in.tree;
    const double R = m.cone.rimRadiusWorld, cell = cellOverR * R;
    glm::dvec3 e1, e2;
    imageFrame(d, e1, e2);
    std::vector<ImageItem> items;
    items.reserve(m.twigs.size() + m.segments.size());
    glm::dvec2 lo(1e300), hi(-1e300);
    for (const forest::TwigPlacement& t : m.twigs) {
        if (t.coneCount <= 0) continue;
        const double dh = forest::twigConeSpacingWorld(m.cone, t);
        // From the first apex to the last cone's needle tips.
        const glm::dvec3 p0 = t.base + t.axis * (0.5 * dh);
        const double len = (t.coneCount - 1) * dh + m.cone.axialReachWorld;
        const double cv = glm::dot(d, t.axis), sv = std::sqrt(std::max(0.0, 1.0 - cv * cv));
        const double silhouette = 2.0 * R * len * sv + kPi * R * R * std::abs(cv);
        const double rho = std::min(twigUnion(in, t, d) / std::max(silhouette, 1e-30), 0.999);
        glm::dvec2 u = project(t.axis, e1, e2);
        u = sv > 1e-6 ? u / glm::length(u) : glm::dvec2(1, 0);
        ImageItem it{project(p0, e1, e2), u, 0.0, len * sv, -R, R, R * std::abs(cv), -std::log1p(-rho)};
        glm::dvec2 a, b;
        bounds(it, a, b);
        lo = glm::min(lo, a);
        hi = glm::max(hi, b);
        items.push_back(it);
    }
    // The wood: opaque cylinders (their mean radius), widened to a cell where thinner, with
    // the coverage spread over the cell.
    for (const forest::BranchSegment& g : m.segments) {
        if (!(g.lengthWorld > 0)) continue;
        const double r = 0.5 * (g.radiusBaseWorld + g.radiusTopWorld), hw = std::max(r, 0.5 * cell);
        const double cv = glm::dot(d, g.axis), sv = std::sqrt(std::max(0.0, 1.0 - cv * cv));
        const double area = 2.0 * r * g.lengthWorld * sv + kPi * r * r * std::abs(cv);
        const double widened = 2.0 * hw * g.lengthWorld * sv + kPi * hw * hw * std::abs(cv);
        const double rho = std::min(area / std::max(widened, 1e-30), 0.999);
        glm::dvec2 u = project(g.axis, e1, e2);
        u = sv > 1e-6 ? u / glm::length(u) : glm::dvec2(1, 0);
        ImageItem it{project(g.base, e1, e2), u, 0.0, g.lengthWorld * sv, -hw, hw, hw * std::abs(cv), -std::log1p(-rho), false};
        glm::dvec2 a, b;
        bounds(it, a, b);
        lo = glm::min(lo, a);
        hi = glm::max(hi, b);
        items.push_back(it);
    }
    if (items.empty()) return 0;
    const glm::dvec2 origin = lo - glm::dvec2(cell);
    const int w = static_cast<int>(std::ceil((hi.x - origin.x) / cell)) + 2;
    const int h = static_cast<int>(std::ceil((hi.y - origin.y) / cell)) + 2;
    std::vector<float> depth(static_cast<std::size_t>(w) * h, 0.0f); // sum of -ln(1 - rho)
    for (const ImageItem& it : items)
        rasterise(it, origin, cell, w, h, [&](std::size_t k) { depth[k] += static_cast<float>(it.alpha); });
    double covered = 0;
    for (float t : depth) covered += 1.0 - std::exp(-static_cast<double>(t));
    return covered * cell * cell;
}

// Level 3's unresolved twig strips (strip.vert, ITEM_KIND 2) or level 2's cone sprites
// (cone_point.vert) at pixel `pixel`, their alpha before the crown scale.
// What layeredItems needs of each twig seen along one view, whatever the footprint.
struct TwigView {
    double dh, cv, sv;
    double U;        // twigUnionFraction
    double cone;     // coneUnionAt
    glm::dvec2 base, axis; // projected base and (unnormalised) axis
};
std::vector<TwigView> twigViews(const CrownOverlapInputs& in, glm::dvec3 d) {
    const forest::TreeModel& m = *in.tree;
    const forest::NeedleParams& np = m.cone.params;
    glm::dvec3 e1, e2;
    imageFrame(d, e1, e2);
    std::vector<TwigView> views;
    views.reserve(m.twigs.size());
    for (const forest::TwigPlacement& t : m.twigs) {
        TwigView v{};
        if (t.coneCount > 0) {
            v.dh = forest::twigConeSpacingWorld(m.cone, t);
            v.cv = glm::dot(d, t.axis);
            v.sv = std::sqrt(std::max(0.0, 1.0 - v.cv * v.cv));
            v.U = twigUnionFraction(in.twigOverlap, np, t.coneCount, v.dh, v.cv);
            v.cone = coneUnionAt(in.coneUnion, v.cv);
            v.base = project(t.base, e1, e2);
            v.axis = project(t.axis, e1, e2);
        }
        views.push_back(v);
    }
    return views;
}

std::vector<ImageItem> layeredItems(const CrownOverlapInputs& in, int level, glm::dvec3 d, double pixel,
                                    const std::vector<TwigView>& views) {
    const forest::TreeModel& m = *in.tree;
    const forest::NeedleParams& np = m.cone.params;
    const double R = m.cone.rimRadiusWorld, l = np.needleLengthWorld, phi = np.needleAngleRad;
    glm::dvec3 e1, e2;
    imageFrame(d, e1, e2);
    std::vector<ImageItem> items;
    std::size_t count = m.segments.size();
    for (const forest::TwigPlacement& t : m.twigs) count += level == 3 ? 1 : static_cast<std::size_t>(std::max(t.coneCount, 0));
    items.reserve(count);
    for (std::size_t ti = 0; ti < m.twigs.size(); ++ti) {
        const forest::TwigPlacement& t = m.twigs[ti];
        if (t.coneCount <= 0) continue;
        const TwigView& v = views[ti];
        const double dh = v.dh, n = t.coneCount, sv = v.sv;
        if (level == 3) {
            // A strip half a pixel (or R) each side, its ends dilated alike; alpha = the twig's
            // union over the strip's area (lodTwigUnionGain), at most 1.
            const double len = n * dh, hw = std::max(R, 0.5 * pixel), ext = hw;
            const double stripArea = 2.0 * hw * (len * sv + 2.0 * ext);
            const glm::dvec2 u = sv > 1e-6 ? v.axis / glm::length(v.axis) : glm::dvec2(1, 0);
            const double twigUnion = v.U * n * v.cone * np.needlesPerCone * np.needleRadiusWorld * l; // as twigUnion()
            items.push_back({v.base, u, -ext, len * sv + ext, -hw, hw, 0.0, std::min(twigUnion / stripArea, 1.0)});
            continue;
        }
        // Level 2: a square of whole pixels about the cone's bounding sphere; alpha as
        // cone_point.vert composes a twig's k overlapping sprites to its union.
        const double radius = std::hypot(0.5 * l * std::cos(phi), l * std::sin(phi));
        const double side = std::max(1.0, std::ceil(2.0 * radius / pixel)) * pixel;
        const double opacity = std::min(np.needlesPerCone * np.needleRadiusWorld * l * v.cone / (side * side), 1.0);
        const double U = v.U;
        const double k = std::clamp(n * side / (n * dh * sv + side), 1.0, n);
        const double target = std::min(U * k * opacity, 0.999);
        const double alphaEach = 1.0 - std::pow(1.0 - target, 1.0 / k);
        for (int c = 0; c < t.coneCount; ++c) {
            // The centre t.base + t.axis ((c + 1/2) dh + l cos(phi) / 2), projected.
            const glm::dvec2 p = v.base + v.axis * ((c + 0.5) * dh + 0.5 * l * std::cos(phi));
            items.push_back({p, glm::dvec2(1, 0), -0.5 * side, 0.5 * side, -0.5 * side, 0.5 * side, 0.0, alphaEach});
        }
    }
    // The wood's strips (strip.vert, ITEM_KIND 1) at their mean radius: alpha = the
    // cylinder's projected area over the strip's; not scaled by the table.
    for (const forest::BranchSegment& g : m.segments) {
        if (!(g.lengthWorld > 0)) continue;
        const double r = 0.5 * (g.radiusBaseWorld + g.radiusTopWorld), hw = std::max(r, 0.5 * pixel), ext = hw;
        const double cv = glm::dot(d, g.axis), sv = std::sqrt(std::max(0.0, 1.0 - cv * cv));
        const double area = 2.0 * r * g.lengthWorld * sv + kPi * r * r * std::abs(cv);
        const double stripArea = 2.0 * hw * (g.lengthWorld * sv + 2.0 * ext);
        glm::dvec2 u = project(g.axis, e1, e2);
        u = sv > 1e-6 ? u / glm::length(u) : glm::dvec2(1, 0);
        items.push_back({project(g.base, e1, e2), u, -ext, g.lengthWorld * sv + ext, -hw, hw, 0.0,
                         std::min(area / stripArea, 1.0), false});
    }
    (void)R;
    return items;
}

std::vector<ImageItem> layeredItems(const CrownOverlapInputs& in, int level, glm::dvec3 d, double pixel) {
    return layeredItems(in, level, d, pixel, twigViews(in, d));
}

// `shift`: the sample grid moved by that fraction of a sample step (the table gives each azimuth
// its own, so that a crown's regular whorls do not alias with one grid in every view).
void itemBounds(const std::vector<ImageItem>& items, glm::dvec2& lo, glm::dvec2& hi) {
    lo = glm::dvec2(1e300);
    hi = glm::dvec2(-1e300);
    for (const ImageItem& it : items) {
        glm::dvec2 a, b;
        bounds(it, a, b);
        lo = glm::min(lo, a);
        hi = glm::max(hi, b);
    }
}

// `box`: the items' bounds (itemBounds) where the caller has them.
void layeredSums(const std::vector<ImageItem>& items, double pixel, double s, int spp, CrownOverlapSums& out,
                 glm::dvec2 shift = glm::dvec2(0.0), const std::pair<glm::dvec2, glm::dvec2>* box = nullptr) {
    if (items.empty()) return;
    glm::dvec2 lo, hi;
    if (box) {
        lo = box->first;
        hi = box->second;
    } else {
        itemBounds(items, lo, hi);
    }
    // The pixel grid anchored on whole pixels, samples at the centres of spp x spp sub-cells.
    const double step = pixel / spp;
    const glm::dvec2 origin = glm::floor(lo / pixel) * pixel - glm::dvec2(pixel) + shift * step;
    const int w = static_cast<int>(std::ceil((hi.x - origin.x) / step)) + 2 * spp;
    const int h = static_cast<int>(std::ceil((hi.y - origin.y) / step)) + 2 * spp;
    // Kept per thread: a fresh pair of grids per call cost more in page faults than in sums.
    thread_local std::vector<float> logT, slope;
    logT.assign(static_cast<std::size_t>(w) * h, 0.0f);
    slope.assign(logT.size(), 0.0f);
    for (const ImageItem& it : items) {
        const double a = std::min((it.scaled ? s : 1.0) * it.alpha, 0.9999);
        const float lt = static_cast<float>(std::log1p(-a)), dl = it.scaled ? static_cast<float>(it.alpha / (1.0 - a)) : 0.0f;
        rasterise(it, origin, step, w, h, [&](std::size_t k) {
            logT[k] += lt;
            slope[k] += dl;
        });
    }
    double covered = 0, dcovered = 0;
    for (std::size_t k = 0; k < logT.size(); ++k) {
        if (logT[k] == 0.0f) continue;
        const double T = std::exp(static_cast<double>(logT[k]));
        covered += 1.0 - T;
        dcovered += T * slope[k];
    }
    out.layeredArea += covered * step * step;
    out.layeredSlope += dcovered * step * step;
}

} // namespace

glm::dvec3 crownOverlapDirection(double elevation, double azimuth) {
    return {std::cos(elevation) * std::cos(azimuth), std::sin(elevation), std::cos(elevation) * std::sin(azimuth)};
}

double coneUnionAt(const std::array<float, kConeUnionEntries>& t, double cosPhiV) {
    const double x = std::clamp(0.5 * (cosPhiV + 1.0), 0.0, 1.0) * (kConeUnionEntries - 1);
    const int i = std::min(static_cast<int>(x), kConeUnionEntries - 2);
    return t[i] + (x - i) * (t[i + 1] - t[i]);
}

double crownOverlapElevation(int i) { return kPi * (-0.5 + double(i) / (kCrownOverlapViews - 1)); }

CrownOverlapSums crownOverlapSums(const CrownOverlapInputs& in, int level, glm::dvec3 dirToEye, double pixelTree,
                                  double alphaScale, int samplesPerPixel, double unionCellOverR) {
    CrownOverlapSums s;
    const glm::dvec3 d = glm::normalize(dirToEye);
    s.unionArea = resolvedUnion(in, d, unionCellOverR);
    layeredSums(layeredItems(in, level, d, pixelTree), pixelTree, alphaScale, samplesPerPixel, s);
    return s;
}

CrownOverlapTable crownOverlapTable(const CrownOverlapInputs& in, const CrownOverlapSampling& sampling) {
    CrownOverlapTable table;
    table.cones.fill(1.0f);
    table.twigs.fill(1.0f);
    // One twig has no twig-twig overlap to correct, and its one silhouette on cells of R / 4
    // is too coarse a union (a lone cone's sprite moved 5 % in tests/lod/test_lod_cone_resolved).
    if (!in.tree || in.tree->twigs.size() < 2) return table;
    const double R = in.tree->cone.rimRadiusWorld;
    // The fitted azimuths: golden-angle steps from 10 degrees, so that none lines up with the
    // branches of a whorl (16 branches: every 22.5 degrees) nor with tests/lod's views.
    // Orthographic sums along d and -d are the same image mirrored (every alpha depends on
    // |d . axis| or on tables symmetric in it): the elevations below the horizontal are those
    // above, seen at the azimuths turned by 180 degrees.
    const int below = sampling.mirror ? (kCrownOverlapViews - 1) / 2 : 0;
    // One task per elevation and level (the threads' shares even out better than by elevation).
    std::atomic<int> next{2 * below};
    auto work = [&]() {
        for (int task; (task = next.fetch_add(1)) < 2 * kCrownOverlapViews;) {
            const int i = task / 2, level = 2 + task % 2;
            std::vector<glm::dvec3> dirs;
            std::vector<std::vector<TwigView>> views;
            std::array<double, kCrownOverlapFootprints> averaged; // the azimuth-averaged scale
            averaged.fill(1.0);
            double unionArea = 0;
            for (int a = 0; a < sampling.azimuths; ++a) {
                dirs.push_back(crownOverlapDirection(crownOverlapElevation(i),
                                                     kPi * (10.0 + 137.50776 * a) / 180.0));
                views.push_back(twigViews(in, dirs.back()));
                unionArea += resolvedUnion(in, dirs.back(), sampling.unionCellOverR);
            }
            {
                // Newton from the previous footprints' scales extrapolated (log-linear in the
                // footprint: the table is smooth in it), from the largest footprint down, so that
                // the dearest, smallest ones (the most samples per sprite) start nearest.
                double last = 1.0, before = 0.0; // the last two footprints' scales (0: none)
                int done = 0;
                for (int j = kCrownOverlapFootprints - 1; j >= 0; --j) {
                    const double pixel = R * kCrownOverlapFootprint0 * std::exp2(j);
                    // Level 3 draws twigs at least a pixel wide (R >= pixel / 2) resolved,
                    // without the table: those entries repeat the first unresolved one.
                    if (level == 3 && pixel < 2.0 * R) continue;
                    double s = done >= 2 ? std::clamp(last * last / before, 0.5 * last, 2.0 * last) : last;
                    std::vector<std::vector<ImageItem>> items;
                    std::vector<std::pair<glm::dvec2, glm::dvec2>> boxes;
                    for (std::size_t a = 0; a < dirs.size(); ++a) {
                        items.push_back(layeredItems(in, level, dirs[a], pixel, views[a]));
                        boxes.emplace_back();
                        itemBounds(items.back(), boxes.back().first, boxes.back().second);
                    }
                    // Sprites of several pixels (footprints below 2 R) need fewer samples.
                    const int spp = pixel < 2.0 * R ? std::max(1, sampling.samplesPerPixel / 2) : sampling.samplesPerPixel;
                    // Newton on the scale, each iteration one rasterisation of the views; a
                    // step smaller than the tolerance (relative) is the last (its error is of
                    // the order of its square: the layered area is smooth and concave in s).
                    for (int iter = 0; iter < sampling.newtonIterations; ++iter) {
                        CrownOverlapSums sum;
                        for (std::size_t a = 0; a < items.size(); ++a) {
                            // The R2 sequence (plastic number) of grid shifts, one per azimuth.
                            const glm::dvec2 shift = sampling.shiftGrid
                                                         ? glm::fract(double(a + 1) * glm::dvec2(0.7548776662, 0.5698402910))
                                                         : glm::dvec2(0.0);
                            layeredSums(items[a], pixel, s, spp, sum, shift, &boxes[a]);
                        }
                        if (!(sum.layeredSlope > 0)) break;
                        const double step = (sum.layeredArea - unionArea) / sum.layeredSlope;
                        const double updated = std::clamp(s - step, 0.05, 4.0);
                        const bool small = std::abs(updated - s) < sampling.tolerance * s;
                        s = updated;
                        if (small) break;
                    }
                    before = last;
                    last = s;
                    ++done;
                    averaged[static_cast<std::size_t>(j)] = s;
                }
            }
            // The azimuth factor: at kCrownOverlapAzimuthSamples evenly spaced azimuths (offset
            // from the cells and from the averaged fit's), one Newton step from the averaged scale
            // per footprint, then harmonics 1 and 2 of log(scale / averaged) (the discrete Fourier
            // sums of the evenly spaced samples) read at the cells' azimuths. Its mean (harmonic 0)
            // stays the averaged fit's, which samples more azimuths; a whorl's 16 branches (a
            // 16-fold ripple) alias into harmonic 0 only.
            constexpr int A = kCrownOverlapAzimuthCells, K = kCrownOverlapAzimuthSamples;
            std::array<std::array<double, A>, kCrownOverlapFootprints> factor{};
            // Level 3 only: level 2 is within its goal on every tree without it (its sprites'
            // rasterisation is the table's dearest part: the factor there would double the
            // start-up); its cells hold the averaged scale.
            const bool ends =
                std::abs(crownOverlapElevation(i)) > 0.5 * kPi - 1e-6; // +-90: no azimuth
            for (int k = 0; k < K && !ends && level == 3 && sampling.azimuthFactor; ++k) {
                const double az = 2.0 * kPi * (k + 0.5) / K + kPi * 10.0 / 180.0;
                const glm::dvec3 d = crownOverlapDirection(crownOverlapElevation(i), az);
                const std::vector<TwigView> v = twigViews(in, d);
                const double unionK = resolvedUnion(in, d, sampling.unionCellOverR);
                const glm::dvec2 shift = sampling.shiftGrid
                                             ? glm::fract(double(sampling.azimuths + k + 1) *
                                                          glm::dvec2(0.7548776662, 0.5698402910))
                                             : glm::dvec2(0.0);
                for (int j = 0; j < kCrownOverlapFootprints; ++j) {
                    const double pixel = R * kCrownOverlapFootprint0 * std::exp2(j);
                    if (level == 3 && pixel < 2.0 * R)
                        continue;
                    const double sBar = averaged[static_cast<std::size_t>(j)];
                    const int spp = pixel < 2.0 * R ? std::max(1, sampling.samplesPerPixel / 2)
                                                    : sampling.samplesPerPixel;
                    CrownOverlapSums sum;
                    layeredSums(layeredItems(in, level, d, pixel, v), pixel, sBar, spp, sum, shift);
                    const double sK =
                        sum.layeredSlope > 0
                            ? std::clamp(sBar - (sum.layeredArea - unionK) / sum.layeredSlope,
                                         0.5 * sBar, 2.0 * sBar)
                            : sBar;
                    const double g = std::log(sK / sBar);
                    for (int a = 0; a < A; ++a) { // harmonics 1, 2 of the samples, read at cell a
                        const double t = 2.0 * kPi * a / A - az; // cell azimuth - sample's
                        factor[static_cast<std::size_t>(j)][static_cast<std::size_t>(a)] +=
                            g * (2.0 / K) * (std::cos(t) + std::cos(2.0 * t));
                    }
                }
            }
            CrownOverlapLevel& out = level == 2 ? table.cones : table.twigs;
            for (int a = 0; a < A; ++a)
                for (int j = 0; j < kCrownOverlapFootprints; ++j)
                    out[static_cast<std::size_t>((i * A + a) * kCrownOverlapFootprints + j)] =
                        static_cast<float>(
                            averaged[static_cast<std::size_t>(j)] *
                            std::exp(
                                factor[static_cast<std::size_t>(j)][static_cast<std::size_t>(a)]));
            for (int j = 0; level == 3 && j < kCrownOverlapFootprints; ++j) {
                if (R * kCrownOverlapFootprint0 * std::exp2(j) >= 2.0 * R) {
                    for (int a = 0; a < A; ++a)
                        for (int k = 0; k < j; ++k)
                            out[static_cast<std::size_t>((i * A + a) * kCrownOverlapFootprints +
                                                         k)] =
                                out[static_cast<std::size_t>((i * A + a) * kCrownOverlapFootprints +
                                                             j)];
                    break;
                }
            }
        }
    };
    const unsigned threads = std::max(1u, std::min(std::thread::hardware_concurrency(), 4u));
    std::vector<std::thread> pool;
    for (unsigned t = 1; t < threads; ++t) pool.emplace_back(work);
    work();
    for (std::thread& t : pool) t.join();
    // Below the horizontal: the elevation above, at the azimuth turned by 180 degrees.
    constexpr int A = kCrownOverlapAzimuthCells;
    for (int i = 0; i < below; ++i)
        for (int a = 0; a < A; ++a)
            for (int j = 0; j < kCrownOverlapFootprints; ++j) {
                const std::size_t to = static_cast<std::size_t>(
                                      (i * A + a) * kCrownOverlapFootprints + j),
                                  from = static_cast<std::size_t>(
                                      ((kCrownOverlapViews - 1 - i) * A + (a + A / 2) % A) *
                                          kCrownOverlapFootprints +
                                      j);
                table.cones[to] = table.cones[from];
                table.twigs[to] = table.twigs[from];
            }
    return table;
}

double crownOverlapScale(const CrownOverlapLevel& t, glm::dvec3 dirToEyeTree, double pixelOverR) {
    constexpr int A = kCrownOverlapAzimuthCells;
    const glm::dvec3 d = glm::normalize(dirToEyeTree);
    const double elevation = std::asin(std::clamp(d.y, -1.0, 1.0));
    const double x = std::clamp((elevation / kPi + 0.5) * (kCrownOverlapViews - 1), 0.0, kCrownOverlapViews - 1.0);
    const double y = std::clamp(std::log2(std::max(pixelOverR, 1e-30) / kCrownOverlapFootprint0), 0.0,
                                kCrownOverlapFootprints - 1.0);
    // The azimuth in cells, periodic.
    double z = std::atan2(d.z, d.x) / (2.0 * kPi) * A;
    z -= A * std::floor(z / A);
    const int i = std::min(static_cast<int>(x), kCrownOverlapViews - 2), j = std::min(static_cast<int>(y), kCrownOverlapFootprints - 2);
    const int a0 = std::min(static_cast<int>(z), A - 1), a1 = (a0 + 1) % A;
    const double fx = x - i, fy = y - j, fz = z - a0;
    auto at = [&](int e, int a, int b) {
        return double(t[static_cast<std::size_t>((e * A + a) * kCrownOverlapFootprints + b)]);
    };
    auto cell = [&](int e, int b) { return (1 - fz) * at(e, a0, b) + fz * at(e, a1, b); };
    return (1 - fx) * ((1 - fy) * cell(i, j) + fy * cell(i, j + 1)) +
           fx * ((1 - fy) * cell(i + 1, j) + fy * cell(i + 1, j + 1));
}

} // namespace conifer::render
