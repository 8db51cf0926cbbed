// Twig shader (level 3, seed §4.2.3): a twig is a cylinder of radius R = l·sin φ filled with
// stacked cones of needles. The eye ray of a fragment crosses that cylinder along a chord; this
// file gives the opacity and the diffuse and specular light that chord reflects, per light,
// self-shadowing included, for needles of unit diffuse and specular coefficients.
//
// Model (why it is not the seed's Eq 19-21; figures in docs/twig.md):
//  * The stacked cones are homogenised into a medium whose needles at a point P are the
//    needles through P: all of the cone at azimuth θ_P, so their axis is a(θ_P) =
//    cos φ·z + sin φ·(cos θ_P, sin θ_P). Needle length per unit volume at distance ρ from the
//    axis is N / (2π ρ dh sin φ): radial needles are denser near the axis (the seed assumes a
//    uniform density, math-notes "three reasons" (1)).
//  * Extinction for a ray of direction D is the needles' own projected area, 2r·s_D per unit
//    length (Eq 5, s_D = |D × a|): σ_D(P) = κ·s_D(a(θ_P))/ρ, κ = N r / (π dh sin φ). Integrated
//    over a period this is exactly the sum of the level-2 cone opacities (Eq 10 over the band),
//    so the twig blends into level 2 at low density, where the seed's own medium (Eq 13:
//    asymptotes, "A per crossing") overestimates side views by π/2 and ignores s_v.
//  * Transmittance is exp(−τ) with τ integrated exactly in a variable u = asinh(y/B) that
//    removes the 1/ρ of the density (y along the chord, B its distance to the axis), and each
//    quadrature step uses the exact exponential of its own depth (no (1−A)^n ≈ 1−nA, which
//    goes negative for τ ≈ 1, math-notes on Eq 20-21).
//  * Reflected light along the chord is ∫ σ_V·(R_needle)·T_V·T_L ds (seed Eq 12) with the needle
//    through P as reflector, so no I_avant/I_arrière choice is needed: R_d is the exact needle
//    form (math-notes on Eq 2), R_s the exact Eq 3 (level 1, needle.glsl).
//  * Shadow depth τ_L(P) is integrated along the shadow ray through the same medium. Near L = V
//    the shadow ray retraces the eye ray through the same needles (the hot spot: the real twig
//    shows no shadow at L = V): the depth both rays share within the correlation distance
//    w/|L − V| (w ≈ a needle's width) is counted once.
// Cost per chord: TWIG_CHORD_STEPS × (TWIG_SHADOW_STEPS + 1) needle evaluations.

#ifndef TWIG_GLSL
#define TWIG_GLSL

#include "lib/needle.glsl"

#ifndef TWIG_CHORD_STEPS
#define TWIG_CHORD_STEPS 8
#endif
#ifndef TWIG_SHADOW_STEPS
#define TWIG_SHADOW_STEPS 6
#endif
#ifndef TWIG_SPECULAR_NODES
#define TWIG_SPECULAR_NODES 8
#endif
// 1: the light reaching a needle is attenuated by the twig's own medium (shadow rays, the
// physical twig of docs/twig.md, measured against a ray caster with shadow rays). 0: no
// shadowing between needles, as level 0's explicit needles (lib/phong.glsl is
// visibility-free) and the cone level (lib/cone.glsl) are shaded: the LOD pass
// (lod/twig_strip.frag) uses 0 so that level 3 reproduces the levels below it.
#ifndef TWIG_SELF_SHADOWING
#define TWIG_SELF_SHADOWING 1
#endif

const float TWIG_PI = 3.14159265358979;

// Geometry and material of a twig, world units (any unit of length, used consistently).
struct TwigParams {
    float needlesPerCone;   // N
    float needleRadius;     // r
    float needleLength;     // l
    float coneAngle;        // φ, radians, needle to twig axis, in (0, π/2]
    float coneSpacing;      // dh, along the axis between successive cones
    float specularExponent; // n, Phong
    // Derived by twigParams():
    float twigRadius;       // R = l sin φ
    float depthScale;       // κ = N r / (π dh sin φ): σ_D = κ s_D / ρ
    float apexRadius;       // ρ_c = N r / π: inside it the needles of a cone touch (coverage 1)
    float hotSpotWidth;     // w: rays closer than w share their needles
};

struct TwigShading {
    float opacity;  // fraction of the chord's (or band's) screen area covered
    float diffuse;  // reflected diffuse light per screen area, unit coefficient and light
    float specular; // reflected specular light per screen area, unit coefficient and light
};

TwigParams twigParams(float needlesPerCone, float needleRadius, float needleLength,
                      float coneAngle, float coneSpacing, float specularExponent) {
    TwigParams p;
    // Clamp to a physical range so that bad uniforms give a finite result, never NaN.
    p.needlesPerCone = max(needlesPerCone, 1.0);
    p.needleLength = max(needleLength, 1e-20);
    p.needleRadius = clamp(needleRadius, 0.0, p.needleLength);
    p.coneAngle = clamp(coneAngle, 1e-3, 0.5 * TWIG_PI);
    p.specularExponent = clamp(specularExponent, 0.0, 1e6);
    float sinPhi = sin(p.coneAngle);
    p.twigRadius = p.needleLength * sinPhi;
    p.coneSpacing = max(coneSpacing, 1e-6 * p.twigRadius);
    p.depthScale = p.needlesPerCone * p.needleRadius / (TWIG_PI * p.coneSpacing * sinPhi);
    p.apexRadius = min(p.needlesPerCone * p.needleRadius / TWIG_PI, 0.5 * p.twigRadius);
    p.apexRadius = max(p.apexRadius, 1e-4 * p.twigRadius);
    // Two needle widths times the mean over orientations of the needle's extent along the
    // separation (log of its aspect ratio): see docs/twig.md, hot spot.
    p.hotSpotWidth = 2.0 * p.needleRadius *
                     (1.0 + (2.0 / TWIG_PI) * log(1.0 + p.needleLength / max(2.0 * p.needleRadius, 1e-20)));
    return p;
}

// The needle's reflected light per unit 2rl, s_v·R_d and s_v·R_s: level 1 (needle.glsl),
// exact forms of Eq 1 and Eq 3.
float twigNeedleDiffuseSv(vec3 L, vec3 V, vec3 a) { return needleDiffuseWeighted(L, V, a); }
float twigNeedleSpecularSv(vec3 L, vec3 V, vec3 a, float n) {
    return length(cross(a, V)) * needleSpecularNodes(L, V, a, n, TWIG_SPECULAR_NODES);
}

// (1 − e^(−x))/x, stable at 0.
float twigExpRatio(float x) {
    return x < 1e-4 ? 1.0 - 0.5 * x : (1.0 - exp(-x)) / x;
}

// A unit vector perpendicular to z (z unit), for the degenerate case D ∥ z.
vec3 twigAnyPerpendicular(vec3 z) {
    vec3 t = abs(z.x) < 0.9 ? vec3(1.0, 0.0, 0.0) : vec3(0.0, 1.0, 0.0);
    return normalize(t - dot(t, z) * z);
}

// Optical depth to the light from a point of the cross-section pPerp (relative to the axis,
// perpendicular to z), through the twig's medium: ∫ σ_L ds along P + s·L out of the cylinder.
float twigShadowDepth(vec3 pPerp, vec3 L, vec3 z, TwigParams p) {
    float cl = dot(L, z);
    vec3 lPerp = L - cl * z;
    float sl = length(lPerp);
    if (sl < 1e-5) return 1e4; // light along the axis: through an endless stack of cones
    vec3 eL = lPerp / sl;
    float yP = dot(pPerp, eL);
    vec3 q = pPerp - yP * eL; // closest point of the shadow line to the axis
    float b2 = dot(q, q);
    float R = p.twigRadius;
    float yExit = sqrt(max(R * R - b2, 0.0));
    yP = min(yP, yExit);
    float B = sqrt(b2 + p.apexRadius * p.apexRadius);
    // y = B sinh u makes dy/ρ_eff = du, ρ_eff = √(ρ² + ρ_c²): the 1/ρ density integrates flat.
    float u0 = asinh(yP / B), u1 = asinh(yExit / B);
    float du = (u1 - u0) / float(TWIG_SHADOW_STEPS);
    float cphi = cos(p.coneAngle), sphi = sin(p.coneAngle);
    float sum = 0.0;
    for (int k = 0; k < TWIG_SHADOW_STEPS; ++k) {
        float y = B * sinh(u0 + (float(k) + 0.5) * du);
        vec3 qPerp = q + y * eL;
        float rho = length(qPerp);
        vec3 dir = rho > 1e-12 * R ? qPerp / rho : eL;
        vec3 a = cphi * z + sphi * dir;
        float la = dot(L, a);
        sum += sqrt(max(1.0 - la * la, 0.0));
    }
    return p.depthScale / sl * sum * du;
}

// One chord: the eye ray at signed distance chordOffset·R from the twig axis (chordOffset in
// [−1, 1]; the sign follows z × (projection of V)). L, V: unit, to light and eye; twigAxis: unit.
TwigShading twigShade(vec3 L, vec3 V, vec3 twigAxis, float chordOffset, TwigParams p) {
    TwigShading result = TwigShading(0.0, 0.0, 0.0);
    vec3 z = normalize(twigAxis);
    float cv = dot(V, z);
    vec3 vPerp = V - cv * z;
    float svTrue = length(vPerp);
    vec3 eV = svTrue > 1e-6 ? vPerp / svTrue : twigAnyPerpendicular(z);
    float sv = max(svTrue, 1e-5); // V along the axis: the chord is endless, opacity → 1
    vec3 eU = cross(z, eV);
    float R = p.twigRadius;
    float xw = clamp(chordOffset, -1.0, 1.0) * R;
    float yEdge = sqrt(max(R * R - xw * xw, 0.0));
    if (yEdge <= 0.0 || p.depthScale <= 0.0) return result;
    float B = sqrt(xw * xw + p.apexRadius * p.apexRadius);
    float uEdge = asinh(yEdge / B);
    float du = 2.0 * uEdge / float(TWIG_CHORD_STEPS);
    float cphi = cos(p.coneAngle), sphi = sin(p.coneAngle);
    float n = p.specularExponent;
    float LmV = length(L - V);
    float correlationDist = p.hotSpotWidth / max(LmV, 1e-6);
    float depthV = 0.0; // τ from the eye to the start of the step
    float T = 1.0;
    for (int k = 0; k < TWIG_CHORD_STEPS; ++k) {
        // March from the eye side (y = +yEdge) to the far side.
        float u = uEdge - (float(k) + 0.5) * du;
        float y = B * sinh(u);
        vec3 pPerp = xw * eU + y * eV;
        float rho = length(pPerp);
        vec3 dir = rho > 1e-12 * R ? pPerp / rho : eV;
        vec3 a = cphi * z + sphi * dir;
        float va = dot(V, a);
        float sNeedleV = sqrt(max(1.0 - va * va, 0.0));
        float stepDepth = p.depthScale / sv * sNeedleV * du;
        // Light reflected by this step: T·∫σ e^(−τ) R = T (1 − e^(−Δτ))·(s_v R)/s_v.
        float weight = T * p.depthScale / sv * du * twigExpRatio(stepDepth);
#if TWIG_SELF_SHADOWING
        float depthL = twigShadowDepth(pPerp, L, z, p);
        // Hot spot: the depth both rays cross within the correlation distance counts once.
        float depthHere = depthV + 0.5 * stepDepth;
        float pathV = (yEdge - y) / sv;
        float q = pathV / correlationDist;
        float g = q < 1.0 ? 1.0 - 0.5 * q : 0.5 / q;
        float sharedDepth = min(depthHere, depthL) * g;
        float TL = exp(-max(depthL - sharedDepth, 0.0));
#else
        const float TL = 1.0;
#endif
        result.diffuse += weight * TL * twigNeedleDiffuseSv(L, V, a);
        result.specular += weight * TL * twigNeedleSpecularSv(L, V, a, n);
        depthV += stepDepth;
        T *= exp(-stepDepth);
    }
    result.opacity = 1.0 - T;
    return result;
}

// The opacity of one chord alone (twigShade's, without the light): the view depth along the
// chord through the medium, exactly integrated in u = asinh(y/B) as in twigShade.
float twigChordOpacity(vec3 V, vec3 twigAxis, float chordOffset, TwigParams p) {
    vec3 z = normalize(twigAxis);
    vec3 vPerp = V - dot(V, z) * z;
    float svTrue = length(vPerp);
    vec3 eV = svTrue > 1e-6 ? vPerp / svTrue : twigAnyPerpendicular(z);
    float sv = max(svTrue, 1e-5);
    vec3 eU = cross(z, eV);
    float R = p.twigRadius;
    float xw = clamp(chordOffset, -1.0, 1.0) * R;
    float yEdge = sqrt(max(R * R - xw * xw, 0.0));
    if (yEdge <= 0.0 || p.depthScale <= 0.0) return 0.0;
    float B = sqrt(xw * xw + p.apexRadius * p.apexRadius);
    float uEdge = asinh(yEdge / B);
    float du = 2.0 * uEdge / float(TWIG_CHORD_STEPS);
    float cphi = cos(p.coneAngle), sphi = sin(p.coneAngle);
    float sum = 0.0;
    for (int k = 0; k < TWIG_CHORD_STEPS; ++k) {
        float y = B * sinh(uEdge - (float(k) + 0.5) * du);
        vec3 pPerp = xw * eU + y * eV;
        float rho = length(pPerp);
        vec3 a = cphi * z + sphi * (rho > 1e-12 * R ? pPerp / rho : eV);
        float va = dot(V, a);
        sum += sqrt(max(1.0 - va * va, 0.0));
    }
    return 1.0 - exp(-p.depthScale / sv * sum * du);
}

// The chord shading averaged over the twig's projected width 2R (and, the medium being
// homogeneous along the axis, over a stacking period). 8-point Gauss-Legendre in t,
// x = sin(π/2·t³): the sine flattens the √(1 − x²) of the chord length at the rim, the cube
// the logarithmic peak of the optical depth at the axis (density ∝ 1/ρ). Measured: a
// uniform chord value exactly, the first-order depth profile within +0.6 %.
// `nodes` (4 or 8) Gauss-Legendre points: 8 for the probe and the reference figures, 4 for
// twigs narrower than a pixel (tests/lod measure the difference).
TwigShading twigShadeWidthAveragedNodes(vec3 L, vec3 V, vec3 twigAxis, TwigParams p, int nodes) {
    TwigShading sum = TwigShading(0.0, 0.0, 0.0);
    int pairs = nodes / 2;
    for (int i = 0; i < nodes; ++i) {
        float x, wt; // node pairs +-x: the negative half mirrors the positive
        gaussLegendreNode(nodes, (i < pairs) ? pairs - 1 - i : i - pairs, x, wt);
        float t = (i < pairs) ? -x : x;
        float psi = 0.5 * TWIG_PI * t * t * t;
        float w = 0.5 * wt * cos(psi) * 1.5 * TWIG_PI * t * t; // ½ dx: mean over x in [−1, 1]
        TwigShading s = twigShade(L, V, twigAxis, sin(psi), p);
        sum.opacity += w * s.opacity;
        sum.diffuse += w * s.diffuse;
        sum.specular += w * s.specular;
    }
    return TwigShading(clamp(sum.opacity, 0.0, 1.0), max(sum.diffuse, 0.0), max(sum.specular, 0.0));
}

TwigShading twigShadeWidthAveraged(vec3 L, vec3 V, vec3 twigAxis, TwigParams p) {
    return twigShadeWidthAveragedNodes(L, V, twigAxis, p, 8);
}

// Tabulated visibility (forest/twig_light_table.hpp): what the eye sees of the twig, ray cast
// once per prototype from its explicit needles. Per view: the twig's band opacity, and the
// share of its visible area in each cell: needles at azimuth θ − θ_V in one of TWIG_LIGHT_BINS
// bins over [−π, π), and which part of them (a quarter of the projected width, or an end cap,
// see twigNeedleParts). It carries what the medium above misses: the radial depth profile,
// the back half of a cone behind its own front half, cone behind cone, needles lying like
// shingles (the eye sees one side or the middle of each), caps seen along the needles.
// The table's owner (lod/twig_table.glsl) defines TWIG_VISIBILITY_TABLE before including this
// file, fills a TwigVisibility and defines twigVisibleShare; lib/ only reads it through that
// function. Without a table (probe/twig.frag) none of this is compiled.
#ifdef TWIG_VISIBILITY_TABLE
#ifndef TWIG_LIGHT_BINS
#define TWIG_LIGHT_BINS 32
#endif
#define TWIG_LIGHT_PARTS 5
struct TwigVisibility {
    float opacity;
    int entry[4];    // the table entries interpolated (lod/twig_table.glsl)
    float weight[4]; // their weights
};
// The share of cell bin · TWIG_LIGHT_PARTS + part (the shares of all cells sum to 1).
float twigVisibleShare(TwigVisibility vis, int cell);

// A needle's light per projected area over each part the table distinguishes, no shadowing,
// as level 0's Phong (lib/phong.glsl). With e1 the unit projection of V normal to the axis a,
// e2 = a × e1, the visible lateral normals are N(α) = cos α e1 + sin α e2, α in [−π/2, π/2],
// with projected width du = cos α dα (u = sin α); quarter q covers u in [−1 + q/2, −½ + q/2],
// i.e. α in [−π/2, −π/6], [−π/6, 0], [0, π/6], [π/6, π/2]. Per quarter, the mean over its width:
//   diffuse  = 2 ∫ (N·L)⁺ cos α dα, closed form: N·L = s_l cos(α − δ_L) and
//              ∫ cos(α − δ) cos α dα = ½(α cos δ + ½ sin(2α − δ)) on the lit part |α − δ_L| < π/2;
//   specular = 2 ∫ ((N·H)⁺)ⁿ I(N·L > 0) cos α dα, N·H = s_h cos(α − δ_H), by 4-point
//              Gauss-Legendre on the quarter ∩ the lit part ∩ the lobe |α − δ_H| < √(40/n)
//              (outside it cosⁿ < e⁻²⁰).
// The mean of the four quarters is seed Eq 1 / Eq 3's R_d / R_s (needleDiffuse,
// needleSpecular), up to the I(N·L > 0) of the specular. The cap facing the eye (normal
// ±a): (N·L)⁺ and ((N·H)⁺)ⁿ I(N·L > 0). diffuse[q], specular[q]: the quarters q = 0..3;
// cap: (diffuse, specular) of the cap.
void twigNeedleParts(vec3 L, vec3 V, vec3 a, float n, out vec4 diffuse, out vec4 specular, out vec2 cap) {
    vec3 vPerp = V - dot(V, a) * a;
    vec3 e1 = length(vPerp) > 1e-6 ? normalize(vPerp) : twigAnyPerpendicular(a);
    vec3 e2 = cross(a, e1);
    vec2 l2 = vec2(dot(L, e1), dot(L, e2));
    float sl = length(l2);
    float halfPi = 0.5 * TWIG_PI;
    float dL = atan(l2.y, l2.x);
    vec3 Hs = L + V;
    bool hasH = dot(Hs, Hs) > 1e-12;
    vec3 H = hasH ? normalize(Hs) : V;
    vec2 h2 = vec2(dot(H, e1), dot(H, e2));
    float dH = atan(h2.y, h2.x);
    float shn = hasH ? needleSinPow(dot(H, a), length(h2), n) : 0.0;
    float lobe = min(halfPi, sqrt(40.0 / max(n, 1e-3)));
    diffuse = vec4(0.0);
    specular = vec4(0.0);
    for (int q = 0; q < 4; ++q) {
        if (sl <= 1e-7) continue;
        // u = sin α in [−1 + q/2, −½ + q/2]
        float lo = asin(clamp(-1.0 + 0.5 * float(q), -1.0, 1.0)), hi = asin(clamp(-0.5 + 0.5 * float(q), -1.0, 1.0));
        float a0 = max(lo, dL - halfPi), a1 = min(hi, dL + halfPi);
        if (!(a1 > a0)) continue;
        float cd = cos(dL);
        diffuse[q] = max(sl * ((a1 - a0) * cd + 0.5 * (sin(2.0 * a1 - dL) - sin(2.0 * a0 - dL))), 0.0);
        float b0 = max(a0, dH - lobe), b1 = min(a1, dH + lobe);
        if (!(shn > 0.0) || !(b1 > b0)) continue;
        float mid = 0.5 * (b0 + b1), halfWidth = 0.5 * (b1 - b0), sum = 0.0;
        for (int i = 0; i < 2; ++i) {
            float x, w;
            gaussLegendreNode(4, i, x, w);
            for (int sgn = -1; sgn <= 1; sgn += 2) {
                float alpha = mid + float(sgn) * x * halfWidth;
                float c = cos(alpha - dH);
                sum += w * (c > 0.0 ? exp(n * log(c)) : 0.0) * cos(alpha);
            }
        }
        specular[q] = 2.0 * shn * sum * halfWidth;
    }
    vec3 capNormal = dot(V, a) >= 0.0 ? a : -a;
    float nl = dot(capNormal, L);
    cap = vec2(max(nl, 0.0), (nl > 0.0 && hasH) ? pow(max(dot(capNormal, H), 0.0), n) : 0.0);
}

// The twig's light from its tabulated visibility, no shadowing between needles (as level 0's
// explicit needles and the cone level): each cell's needles, at the middle azimuth of their
// bin, reflect the exact light of the part the eye sees (twigNeedleParts). Within the bins,
// this is the explicit twig's light (measured in tests/twig, docs/twig.md). Same result as
// twigShade: opacity, and light per screen area (premultiplied by the opacity).
TwigShading twigShadeVisible(vec3 L, vec3 V, vec3 twigAxis, TwigParams p, TwigVisibility vis) {
    vec3 z = normalize(twigAxis);
    vec3 vPerp = V - dot(V, z) * z;
    vec3 eV = length(vPerp) > 1e-6 ? normalize(vPerp) : twigAnyPerpendicular(z);
    vec3 eU = cross(z, eV);
    float cphi = cos(p.coneAngle), sphi = sin(p.coneAngle);
    float diffuse = 0.0, specular = 0.0;
    for (int b = 0; b < TWIG_LIGHT_BINS; ++b) {
        int cell = b * TWIG_LIGHT_PARTS;
        vec4 w = vec4(twigVisibleShare(vis, cell), twigVisibleShare(vis, cell + 1), twigVisibleShare(vis, cell + 2),
                      twigVisibleShare(vis, cell + 3));
        float wCap = twigVisibleShare(vis, cell + 4);
        if (!(dot(w, vec4(1.0)) + wCap > 0.0)) continue;
        float theta = TWIG_PI * (2.0 * (float(b) + 0.5) / float(TWIG_LIGHT_BINS) - 1.0);
        vec3 a = cphi * z + sphi * (cos(theta) * eV + sin(theta) * eU);
        vec4 d, s;
        vec2 cap;
        twigNeedleParts(L, V, a, p.specularExponent, d, s, cap);
        diffuse += dot(w, d) + wCap * cap.x;
        specular += dot(w, s) + wCap * cap.y;
    }
    float opacity = clamp(vis.opacity, 0.0, 1.0);
    return TwigShading(opacity, max(diffuse, 0.0) * opacity, max(specular, 0.0) * opacity);
}

#endif // TWIG_VISIBILITY_TABLE

// The seed's linear form, for comparison (Eq 19-21, typos corrected per math-notes): first
// order opacity α = α_Fv + α_Rv, α_F = (A R/dh)(π/4) K, K = |cot φ − cot φ_r| (front),
// K̄ = |cot φ + cot φ_r| (back); I_avant / I_arrière = the level-2 front / back half-cone mean
// needle reflectance (s_v-weighted, 8-point midpoint in θ, math-notes on Eq 7); ψ = angle of
// L and V projected on the cross-section. Valid only for sparse twigs (τ ≲ 0.1); clamped to
// opacity in [0, 1] and non-negative light, which is the only change to the seed's formulas.
TwigShading twigShadeSeedLinear(vec3 L, vec3 V, vec3 twigAxis, TwigParams p) {
    vec3 z = normalize(twigAxis);
    float cv = dot(V, z), cl = dot(L, z);
    vec3 vPerp = V - cv * z, lPerp = L - cl * z;
    float sv = max(length(vPerp), 1e-5), sl = max(length(lPerp), 1e-5);
    vec3 eV = length(vPerp) > 1e-6 ? vPerp / length(vPerp) : twigAnyPerpendicular(z);
    vec3 eL = length(lPerp) > 1e-6 ? lPerp / length(lPerp) : eV;
    vec3 eU = cross(z, eV);
    float cotPhi = cos(p.coneAngle) / sin(p.coneAngle);
    float cotV = cv / sv, cotL = cl / sl;
    float a = p.needlesPerCone * p.needleRadius / (2.0 * p.coneSpacing); // A R π / (4 dh)
    float aFv = a * abs(cotPhi - cotV), aRv = a * abs(cotPhi + cotV);
    float aFl = a * abs(cotPhi - cotL), aRl = a * abs(cotPhi + cotL);
    float cosPsi = dot(eV, eL);
    // Level-2 half-cone mean reflectances (front: θ within π/2 of θ_V).
    float cphi = cos(p.coneAngle), sphi = sin(p.coneAngle);
    vec3 frontD = vec3(0.0), backD = vec3(0.0); // (Σ s_v R_d, Σ s_v R_s, Σ s_v)
    for (int k = 0; k < 8; ++k) {
        float th = -0.5 * TWIG_PI + (float(k) + 0.5) * TWIG_PI / 8.0;
        vec3 af = cphi * z + sphi * (cos(th) * eV + sin(th) * eU);
        vec3 ab = cphi * z - sphi * (cos(th) * eV + sin(th) * eU);
        frontD += vec3(twigNeedleDiffuseSv(L, V, af),
                       twigNeedleSpecularSv(L, V, af, p.specularExponent),
                       sqrt(max(1.0 - dot(V, af) * dot(V, af), 0.0)));
        backD += vec3(twigNeedleDiffuseSv(L, V, ab),
                      twigNeedleSpecularSv(L, V, ab, p.specularExponent),
                      sqrt(max(1.0 - dot(V, ab) * dot(V, ab), 0.0)));
    }
    vec2 iFront = frontD.xy / max(frontD.z, 1e-12);
    vec2 iBack = backD.xy / max(backD.z, 1e-12);
    float c = 8.0 / (3.0 * TWIG_PI * TWIG_PI);
    float fFront = 1.0 - c * (2.0 * aFv + (1.0 - cosPsi) * aRl + (3.0 - cosPsi) * aFl);
    float fBack = 1.0 - c * (4.0 * aFv + 2.0 * aRv + (1.0 + cosPsi) * aRl + (3.0 + cosPsi) * aFl);
    vec2 light = iFront * aFv * fFront + iBack * aRv * fBack;
    return TwigShading(clamp(aFv + aRv, 0.0, 1.0), max(light.x, 0.0), max(light.y, 0.0));
}

#endif // TWIG_GLSL
