#include "forest/tree.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>

#include <glm/geometric.hpp>

#include "core/error.hpp"

namespace conifer::forest {

namespace {

enum class Kind {
    Draw,      // F
    Move,      // f
    Segment,   // N, M1..M4 (fixed order)
    Twig,      // L1, L2
    Turn,      // + -
    Pitch,     // & ^
    Roll,      // \ /
    TurnAround, // |
    RollHorizontal, // $
    Cut,        // %
    Push,
    Pop,
    Width, // !
    Ignored,
};

struct SymbolInfo {
    Kind kind = Kind::Ignored;
    int order = 0;      // for Segment
    double sign = 1;    // for rotations
    std::size_t maxParams = 0;
};

SymbolInfo classify(const std::string& s) {
    if (s == "F") return {Kind::Draw, 0, 1, 1};
    if (s == "f") return {Kind::Move, 0, 1, 1};
    if (s == "N") return {Kind::Segment, 0, 1, 2};
    if (s == "M1" || s == "M2") return {Kind::Segment, 1, 1, 2};
    if (s == "M3" || s == "M4") return {Kind::Segment, 2, 1, 2};
    if (s == "L1" || s == "L2") return {Kind::Twig, 0, 1, 3};
    if (s == "+") return {Kind::Turn, 0, 1, 1};
    if (s == "-") return {Kind::Turn, 0, -1, 1};
    if (s == "&") return {Kind::Pitch, 0, 1, 1};
    if (s == "^") return {Kind::Pitch, 0, -1, 1};
    if (s == "\\") return {Kind::Roll, 0, 1, 1};
    if (s == "/") return {Kind::Roll, 0, -1, 1};
    if (s == "|") return {Kind::TurnAround, 0, 1, 0};
    if (s == "$") return {Kind::RollHorizontal, 0, 1, 0};
    if (s == "%") return {Kind::Cut, 0, 1, 0};
    if (s == "[") return {Kind::Push, 0, 1, 0};
    if (s == "]") return {Kind::Pop, 0, 1, 0};
    if (s == "!") return {Kind::Width, 0, 1, 1};
    return {};
}

std::string num(double v) {
    std::ostringstream s;
    s.precision(9);
    s << v;
    return s.str();
}

struct Where {
    const std::string& source;
    std::string operator()(std::size_t index, const lsystem::Module& m) const {
        return source + ": module " + std::to_string(index) + " '" + m.symbol + "'";
    }
};

// Checks the parameters of one module that the turtle interprets.
void checkModule(const lsystem::Module& m, const SymbolInfo& info, std::size_t index,
                 const Where& where, double maxLengthWorld) {
    if (m.params.size() > info.maxParams)
        throw InputError(where(index, m), "has " + std::to_string(m.params.size()) +
                                              " parameters, expected at most " +
                                              std::to_string(info.maxParams));
    for (double p : m.params)
        if (!std::isfinite(p))
            throw InputError(where(index, m), "parameter " + num(p) + " is not a finite number");
    const bool hasLength =
        info.kind == Kind::Draw || info.kind == Kind::Move || info.kind == Kind::Segment;
    if (hasLength && !m.params.empty() && m.params[0] < 0)
        throw InputError(where(index, m), "length " + num(m.params[0]) + " is negative");
    if (info.kind == Kind::Segment && m.params.size() > 1 && m.params[1] <= 0)
        throw InputError(where(index, m), "radius " + num(m.params[1]) + " is not > 0");
    if (info.kind == Kind::Width) {
        if (m.params.empty())
            throw InputError(where(index, m), "needs a width, e.g. !(0.1)");
        if (m.params[0] <= 0)
            throw InputError(where(index, m), "width " + num(m.params[0]) + " is not > 0");
    }
    // Lengths, radii and widths (the first two parameters of F f N M, the width of !, the
    // length of L(n, N, length)) are bounded, so that the tree's coordinates stay finite.
    const bool lengthLike = hasLength || info.kind == Kind::Width || info.kind == Kind::Twig;
    for (std::size_t k = 0; lengthLike && k < m.params.size(); ++k) {
        if (info.kind == Kind::Twig && k < 2) continue; // a count, not a length
        if (m.params[k] > maxLengthWorld)
            throw InputError(where(index, m), "length " + num(m.params[k]) +
                                                  " m is over the limit of " +
                                                  num(maxLengthWorld) + " m");
    }
}

int coneCountOf(const lsystem::Module& m, const TurtleParams& params, std::size_t index,
                const Where& where) {
    // L(n, N[, length]): N restates the needles per cone; one tree has one kind of needle
    // cone (the shaders' uniforms), so it must agree with TurtleParams::needles.
    if (m.params.size() > 1 && m.params[1] != params.needles.needlesPerCone)
        throw InputError(where(index, m),
                         "needles per cone " + num(m.params[1]) + " differs from the tree's " +
                             std::to_string(params.needles.needlesPerCone) +
                             " (needles.needlesPerCone): one tree has one kind of needle cone");
    if (m.params.size() > 2 && m.params[2] <= 0)
        throw InputError(where(index, m), "length " + num(m.params[2]) + " is not > 0");
    if (m.params.empty()) return params.defaultConesPerTwig;
    const double n = m.params[0];
    if (n < 1 || n != std::floor(n))
        throw InputError(where(index, m),
                         "cone count " + num(n) + " is not a whole number >= 1");
    if (n > static_cast<double>(params.limits.maxConesPerTwig))
        throw InputError(where(index, m), "cone count " + num(n) + " is over the limit " +
                                              std::to_string(params.limits.maxConesPerTwig));
    return static_cast<int>(n);
}

// The index of the ']' that closes the branch module `cut` is in (modules.size() when it is
// outside any branch): a `%` cuts everything from itself to there (ABOP, cpfg). The string
// is balanced (checked in pass 1 before anything is skipped).
std::size_t cutEnd(const lsystem::ModuleString& modules, std::size_t cut) {
    int depth = 0;
    for (std::size_t j = cut + 1; j < modules.size(); ++j) {
        if (modules[j].symbol == "[") ++depth;
        else if (modules[j].symbol == "]" && depth-- == 0) return j;
    }
    return modules.size();
}

struct TurtleState {
    glm::dvec3 position{0.0};
    glm::dvec3 heading{0.0, 1.0, 0.0}; // H
    glm::dvec3 left{-1.0, 0.0, 0.0};   // L
    glm::dvec3 up{0.0, 0.0, 1.0};      // U = H × L
    double radiusWorld = 0;
    int order = 0;
    bool widthSet = false; // !(w) since the last segment: overrides the order's start radius
};

// Rotates `a` towards `b` by `angleRad` (a, b orthonormal): the rotation about a × b.
void rotatePair(glm::dvec3& a, glm::dvec3& b, double angleRad) {
    const double c = std::cos(angleRad), s = std::sin(angleRad);
    const glm::dvec3 na = c * a + s * b;
    const glm::dvec3 nb = -s * a + c * b;
    a = na;
    b = nb;
}

// Keeps the frame orthonormal over long strings (rounding drift of many rotations).
void orthonormalise(TurtleState& t) {
    t.heading = glm::normalize(t.heading);
    t.left = glm::normalize(t.left - glm::dot(t.left, t.heading) * t.heading);
    t.up = glm::cross(t.heading, t.left);
}

void growCapsule(Bounds& b, bool& first, const glm::dvec3& p0, const glm::dvec3& p1, double r) {
    const glm::dvec3 lo = glm::min(p0, p1) - glm::dvec3(r);
    const glm::dvec3 hi = glm::max(p0, p1) + glm::dvec3(r);
    if (first) {
        b.min = lo;
        b.max = hi;
        first = false;
    } else {
        b.min = glm::min(b.min, lo);
        b.max = glm::max(b.max, hi);
    }
}

} // namespace

TreeModel interpretTree(const lsystem::ModuleString& modules, const TurtleParams& params) {
    const Where where{params.sourceName};
    TreeModel model;
    model.needles = params.needles;
    model.cone = deriveNeedleCone(params.needles, params.sourceName + ": needles", params.limits);

    // Pass 1: validate every module and count what the tree will hold, so that the limits
    // are checked before any geometry is allocated.
    std::int64_t segments = 0, twigs = 0, cones = 0;
    int depth = 0;
    for (std::size_t i = 0; i < modules.size(); ++i) {
        const lsystem::Module& m = modules[i];
        if (m.symbol == "[") ++depth;
        else if (m.symbol == "]" && --depth < 0) throw InputError(where(i, m), "']' without a matching '['");
    }
    if (depth != 0)
        throw InputError(params.sourceName, std::to_string(depth) + " '[' never closed by ']'");
    for (std::size_t i = 0; i < modules.size(); ++i) {
        const lsystem::Module& m = modules[i];
        const SymbolInfo info = classify(m.symbol);
        if (info.kind == Kind::Ignored) continue;
        checkModule(m, info, i, where, params.limits.maxLengthWorld);
        switch (info.kind) {
        case Kind::Cut: {
            // Nothing after a % in its branch is drawn, so nothing there is counted or
            // checked; the loop goes on at the branch's ']'.
            // (What is skipped is balanced, so the depth count is unchanged.)
            i = cutEnd(modules, i) - 1;
            break;
        }
        case Kind::Draw:
        case Kind::Segment: ++segments; break;
        case Kind::Twig:
            ++twigs;
            cones += coneCountOf(m, params, i, where);
            break;
        case Kind::Push:
            if (++depth > params.limits.maxBranchDepth)
                throw InputError(where(i, m), "branch nesting " + std::to_string(depth) +
                                                  " is over the limit " +
                                                  std::to_string(params.limits.maxBranchDepth));
            break;
        case Kind::Pop:
            if (--depth < 0) throw InputError(where(i, m), "']' without a matching '['");
            break;
        default: break;
        }
    }
    if (depth != 0)
        throw InputError(params.sourceName, std::to_string(depth) + " '[' never closed by ']'");
    const std::int64_t needles = cones * params.needles.needlesPerCone;
    if (segments > params.limits.maxSegmentsPerTree)
        throw InputError(params.sourceName, std::to_string(segments) +
                                                " branch segments, over the limit " +
                                                std::to_string(params.limits.maxSegmentsPerTree));
    if (twigs > params.limits.maxTwigsPerTree)
        throw InputError(params.sourceName,
                         std::to_string(twigs) + " twigs, over the limit " +
                             std::to_string(params.limits.maxTwigsPerTree));
    if (needles > params.limits.maxNeedlesPerTree)
        throw InputError(params.sourceName,
                         std::to_string(needles) + " needles (" + std::to_string(cones) +
                             " cones x " + std::to_string(params.needles.needlesPerCone) +
                             "), over the limit " +
                             std::to_string(params.limits.maxNeedlesPerTree));
    model.segments.reserve(static_cast<std::size_t>(segments));
    model.twigs.reserve(static_cast<std::size_t>(twigs));

    // Pass 2: walk.
    const double degToRad = std::numbers::pi / 180.0;
    const double startRadius[3] = {params.trunkRadiusWorld, params.order1RadiusWorld,
                                   params.order2RadiusWorld};
    TurtleState t;
    t.radiusWorld = params.trunkRadiusWorld;
    std::vector<TurtleState> stack;
    for (std::size_t i = 0; i < modules.size(); ++i) {
        const lsystem::Module& m = modules[i];
        const SymbolInfo info = classify(m.symbol);
        const double angleRad =
            (m.params.empty() ? params.defaultAngleDeg : m.params[0]) * degToRad * info.sign;
        switch (info.kind) {
        case Kind::Draw:
        case Kind::Segment: {
            const double length = m.params.empty() ? params.defaultStepWorld : m.params[0];
            const int order = info.kind == Kind::Draw ? t.order : info.order;
            double radiusBase = t.radiusWorld;
            if (m.params.size() > 1)
                radiusBase = m.params[1];
            else if (order > t.order && !t.widthSet)
                radiusBase = std::min(t.radiusWorld, startRadius[order]);
            const double radiusTop =
                std::max(params.minRadiusWorld, radiusBase - params.taperSlope * length);
            if (length > 0) {
                BranchSegment s;
                s.base = t.position;
                s.axis = t.heading;
                s.lengthWorld = length;
                s.radiusBaseWorld = radiusBase;
                s.radiusTopWorld = std::min(radiusBase, radiusTop);
                s.order = order;
                model.segments.push_back(s);
                t.position = s.top();
                t.radiusWorld = s.radiusTopWorld;
            }
            t.order = order;
            t.widthSet = false;
            break;
        }
        case Kind::Move:
            t.position += t.heading * (m.params.empty() ? params.defaultStepWorld : m.params[0]);
            break;
        case Kind::Twig: {
            TwigPlacement twig;
            twig.base = t.position;
            twig.axis = t.heading;
            twig.reference = t.left;
            twig.coneCount = coneCountOf(m, params, i, where);
            if (m.params.size() > 2) {
                // L(n, N, length): n cones spread over the next `length`, in place; the branch
                // segment that follows in the grammar carries them.
                twig.coneSpacingWorld = m.params[2] / twig.coneCount;
            } else {
                twig.coneSpacingWorld = model.cone.coneSpacingWorld;
                t.position += t.heading * twigLengthWorld(model.cone, twig.coneCount);
            }
            model.twigs.push_back(twig);
            break;
        }
        case Kind::Turn: // about U: H towards L
            rotatePair(t.heading, t.left, angleRad);
            orthonormalise(t);
            break;
        case Kind::Pitch: // about L: H towards −U
            rotatePair(t.heading, t.up, -angleRad);
            orthonormalise(t);
            break;
        case Kind::Roll: // about H: L towards U
            rotatePair(t.left, t.up, angleRad);
            orthonormalise(t);
            break;
        case Kind::TurnAround:
            t.heading = -t.heading;
            t.left = -t.left;
            break;
        case Kind::RollHorizontal: {
            // ABOP p. 57: roll about H so that L is horizontal, L = V x H / |V x H| with V the
            // world's up (+Y), U = H x L. With H vertical no roll makes L horizontal in a
            // unique way (it already is): the frame stays.
            const glm::dvec3 v{0.0, 1.0, 0.0};
            const glm::dvec3 l = glm::cross(v, t.heading);
            const double len = glm::length(l);
            if (len > 1e-9) {
                t.left = l / len;
                t.up = glm::cross(t.heading, t.left);
            }
            break;
        }
        case Kind::Cut: i = cutEnd(modules, i) - 1; break;
        case Kind::Push: stack.push_back(t); break;
        case Kind::Pop:
            t = stack.back();
            stack.pop_back();
            break;
        case Kind::Width:
            t.radiusWorld = m.params[0] / 2;
            t.widthSet = true;
            break;
        case Kind::Ignored: break;
        }
    }

    // Bounds: each segment is inside the capsule of its axis and base radius; each twig's
    // needles are inside the capsule from its base to its last apex + l·cos φ, of radius
    // R = l·sin φ (a needle's distance from the axis is at most R).
    bool first = true;
    for (const BranchSegment& s : model.segments)
        growCapsule(model.bounds, first, s.base, s.top(), s.radiusBaseWorld);
    const auto twigEnd = [&](const TwigPlacement& w) {
        return w.base + w.axis * ((w.coneCount - 0.5) * twigConeSpacingWorld(model.cone, w) +
                                  model.cone.axialReachWorld);
    };
    for (const TwigPlacement& w : model.twigs)
        growCapsule(model.bounds, first, w.base, twigEnd(w), model.cone.rimRadiusWorld);
    model.sphereCentre = 0.5 * (model.bounds.min + model.bounds.max);
    double radius = 0;
    const auto grow = [&](const glm::dvec3& p0, const glm::dvec3& p1, double r) {
        radius = std::max(radius, std::max(glm::length(p0 - model.sphereCentre),
                                           glm::length(p1 - model.sphereCentre)) +
                                      r);
    };
    for (const BranchSegment& s : model.segments) grow(s.base, s.top(), s.radiusBaseWorld);
    for (const TwigPlacement& w : model.twigs) grow(w.base, twigEnd(w), model.cone.rimRadiusWorld);
    model.sphereRadiusWorld = radius;
    return model;
}

} // namespace conifer::forest
