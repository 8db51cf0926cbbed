#pragma once
// A tree as data: the branch segments and the twigs that the turtle draws from an L-system
// ModuleString (seed §3: the symbols N, M1..M4, L1, L2 of the pine grammars), in tree space:
// metres, Y up, the trunk's foot at the origin.
//
// Turtle (ABOP conventions): the heading H starts at +Y, left L at −X and up U at +Z, so
// H × L = U and, seen from +Z, "+" turns counter-clockwise. Angles are in degrees.
//
//   F(l)         draws a segment of length l (default TurtleParams::defaultStepWorld) on the
//                current axis (its order is that of the last N/M drawn in this branch, 0 at
//                first) and moves to its end.
//   f(l)         moves by l without drawing.
//   N(l[,r])     draws a trunk segment (order 0) of length l, base radius r if given.
//   M1, M2(l[,r]) draw an order-1 branch segment; M2 is M1's mirror, the mirroring is in the
//                grammar's angles, so the turtle draws both the same way.
//   M3, M4(l[,r]) draw an order-2 branch segment (M4 the mirror of M3).
//   L1(n), L2(n) places a twig of n needle cones (default defaultConesPerTwig) at the current
//                position along the heading, azimuth reference L, cones dh apart, and moves
//                to its end (n·dh), so L1(4) L1(4) is L1(8). L2 is the twig of the mirror
//                branch: same geometry.
//   L1(n, N), L1(n, N, len)  (the form of assets/grammars/*_pine.lsys): N restates the needles
//                per cone and must equal needles.needlesPerCone; with `len`, the n cones are
//                spread evenly over the next len along the heading (spacing len/n, apex k at
//                (k + ½)·len/n) and the turtle does not move: the M segment that follows
//                carries them.
//   +(a) -(a)    turn left / right by a about U (H towards L / towards −L).
//   &(a) ^(a)    pitch down / up by a about L (H towards −U / towards U).
//   \(a) /(a)    roll left / right by a about H (L towards U / towards −U).
//   |            turn 180° about U.
//   $            roll about H until L is horizontal (ABOP p. 57: L = V × H / |V × H|, V = +Y,
//                U = H × L); with H vertical the frame is left as it is.
//   %            cut: the rest of the branch (up to its ']', or the end of the string) is not
//                drawn (ABOP's cut symbol; the derivation already erases it, lsystem/derive.hpp,
//                so this matters only for strings that did not come from derive()).
//   [ ]          push / pop position, frame, radius and axis order.
//   !(w)         sets the width (diameter, as in ABOP) to w: the next segment's base radius
//                is w/2, even where it starts a new axis order.
//   anything else is a non-terminal (A, B, D1...) and is ignored.
//
// Radii, when a segment gives none: a segment starts at the current radius, except that the
// first segment of a higher order (M1 after N, M3 after M1) starts at
// min(current radius, TurtleParams::order{1,2}RadiusWorld), so a branch is never thicker than
// its parent. Along a segment the radius shrinks linearly by taperSlope per metre, never below
// minRadiusWorld, and the next segment continues from the top radius. Zero-length segments
// draw nothing.
#include <cstdint>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "forest/limits.hpp"
#include "forest/needle_cone.hpp"
#include "forest/twig.hpp"
#include "lsystem/module.hpp"

namespace conifer::forest {

struct TurtleParams {
    std::string sourceName = "tree"; // for errors: "<sourceName>: module 12 'F': ..."
    double defaultStepWorld = 1.0;   // F, f, N, M without a length
    double defaultAngleDeg = 30.0;   // + - & ^ \ / without an angle
    double trunkRadiusWorld = 0.15;  // radius at the foot of the tree
    double order1RadiusWorld = 0.03; // start radius of an order-1 axis (M1, M2)
    double order2RadiusWorld = 0.01; // start radius of an order-2 axis (M3, M4)
    double taperSlope = 0.01;        // radius lost per metre of segment (dimensionless)
    double minRadiusWorld = 0.002;
    int defaultConesPerTwig = 8;
    NeedleParams needles;
    ForestLimits limits;
};

struct BranchSegment {
    glm::dvec3 base{0.0};
    glm::dvec3 axis{0.0, 1.0, 0.0}; // unit
    double lengthWorld = 0;
    double radiusBaseWorld = 0;
    double radiusTopWorld = 0;
    int order = 0; // 0 trunk, 1 (M1, M2), 2 (M3, M4)

    glm::dvec3 top() const { return base + axis * lengthWorld; }
};

struct Bounds {
    glm::dvec3 min{0.0};
    glm::dvec3 max{0.0};
};

struct TreeModel {
    std::vector<BranchSegment> segments;
    std::vector<TwigPlacement> twigs;
    NeedleParams needles;
    NeedleCone cone; // derived from `needles` by deriveNeedleCone
    // Conservative bounds of all wood and all needles (every needle tip lies inside).
    Bounds bounds;
    glm::dvec3 sphereCentre{0.0};
    double sphereRadiusWorld = 0;
};

// Walks `modules` with the turtle above. Throws InputError (where = "<sourceName>: module
// <index> '<symbol>'") for a length < 0, a radius <= 0, a non-finite parameter, a cone
// count that is not a whole number >= 1, too many parameters, an unbalanced [ or ], and —
// before any geometry is built — for a tree over `params.limits` (segments, twigs, cones per
// twig, needles per tree, bracket depth). Bad needle parameters are reported under
// "<sourceName>: needles.<key>".
TreeModel interpretTree(const lsystem::ModuleString& modules, const TurtleParams& params);

} // namespace conifer::forest
