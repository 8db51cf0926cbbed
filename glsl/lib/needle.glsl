// Level 1 of the hierarchy: the analytic shader of one needle (seed §4.2.1, printed "3.2.1").
// A needle is a cylinder of radius r, length l, unit axis `axis`; V (to the eye) and L (to the
// light) are unit vectors. For any X: c_x = axis.X, s_x = |X - c_x axis| = |axis x X|.
// Shading is the pixel average over the lateral surface (Eq 1, Eq 3); the end caps enter the
// coverage only (needleProjectedArea), their shading is not modelled (they are < 2 % of the
// area at r/l = 0.01). See docs/shading.md for the derivations and the measured accuracy.
#ifndef CONIFER_NEEDLE_GLSL
#define CONIFER_NEEDLE_GLSL

#include "lib/shading_common.glsl"

// s_v R_d: seed Eq 1 times s_v, in the projection-free form of math-notes:
//   s_v R_d = (|P| + (pi - atan2(|P|, Q)) Q) / 4,  P = (V x L).axis,  Q = (axis x V).(axis x L)
// (= s_v s_l (sin D + (pi - D) cos D) / 4, D the unsigned angle between V_p and L_p).
// Continuous as V -> axis; this is what the cone integrates (seed Eq 6).
float needleDiffuseWeighted(vec3 L, vec3 V, vec3 axis) {
    float P = abs(dot(cross(V, L), axis));
    float Q = dot(cross(axis, V), cross(axis, L));
    return max(0.25 * (P + (PI - safeAtan2(P, Q, HALF_PI)) * Q), 0.0);
}

// R_d, seed Eq 2 with D the *unsigned* angle between the projections V_p and L_p (the
// printed |alpha_v - alpha_l| of two atan2 angles is wrong by up to 200 %):
//   R_d = s_l / 4 (sin D + (pi - D) cos D).
// With V exactly along the axis (s_v = 0) no lateral surface is seen and V_p has no
// direction; we return the azimuthal mean s_l / pi there (the form is bounded either way).
float needleDiffuse(vec3 L, vec3 V, vec3 axis) {
    vec3 aL = cross(axis, L);
    float sL = length(aL);
    vec3 dirV, dirL;
    bool hasV = directionOf(cross(axis, V), dirV);
    bool hasL = directionOf(aL, dirL);
    if (!hasL) return 0.0;
    if (!hasV) return sL / PI;
    float D = angleBetween(dirV, dirL);
    return max(0.25 * sL * (sin(D) + (PI - D) * cos(D)), 0.0);
}

// Gamma(b) / Gamma(b + 1/2) for b >= 1/2: upward recurrence to b >= 8, then the asymptotic
// series of Gamma(b + 1/2) / Gamma(b) (relative error < 5e-8, checked against lgamma).
float gammaRatioHalf(float b) {
    float f = 1.0;
    for (int i = 0; i < 8 && b < 8.0; ++i) {
        f *= (b + 0.5) / b;
        b += 1.0;
    }
    float ib = 1.0 / b;
    float s = sqrt(b) * (1.0 + ib * (-1.0 / 8.0 + ib * (1.0 / 128.0 + ib * (5.0 / 1024.0
                - ib * (21.0 / 32768.0)))));
    return f / s;
}

// W = int_{-pi/2}^{pi/2} cos^(n+1) t dt = B(1/2, (n+2)/2) = sqrt(pi) G((n+2)/2) / G((n+3)/2)
// (the seed's sqrt(2 pi / n) is its large-n limit: 7 % high at n = 10).
float needleSpecularLobeWidth(float n) {
    return 1.7724538509055159 * gammaRatioHalf(0.5 * n + 1.0);
}

// G(d) = int_{d - pi/2}^{pi/2} cos^n t cos(t - d) dt, d in [0, pi]: seed Eq 3 reduced to one
// angle (t = azimuth from H_p; cos^n clamped by I(N.H > 0); visibility I(N.V > 0) cuts the
// lower end). R_s = s_h^n G(d) / 2. Since cos^n t <= exp(-n t^2 / 2), the integrand is below
// e^-20 of its peak beyond T = sqrt(40 / n): the lobe is fully visible for d <= pi/2 - T
// (G = W cos d, the sin^(n+2) d / (n+1) term is < e^-20 there) and invisible for
// d >= pi/2 + T. Between, Gauss-Legendre on [lo, 0] and [0, T] (split at the peak):
// 16 nodes give < 1e-6 of the value (or 1e-4 of the peak) for every n in [1, 1e4] (double
// precision check, docs/shading.md).
float needleSpecularLobe(float d, float n, int nodes) {
    float T = min(HALF_PI, sqrt(40.0 / n));
    if (d <= HALF_PI - T) return needleSpecularLobeWidth(n) * cos(d);
    if (d >= HALF_PI + T) return 0.0;
    float lo = max(d - HALF_PI, -T);
    float sum = 0.0;
    for (int panel = 0; panel < 2; ++panel) {
        float a = (panel == 0) ? lo : max(lo, 0.0);
        float b = (panel == 0) ? min(0.0, T) : T;
        if (b <= a) continue;
        float mid = 0.5 * (a + b), halfLen = 0.5 * (b - a);
        for (int i = 0; i < nodes / 2; ++i) {
            float x, w;
            gaussLegendreNode(nodes, i, x, w);
            float t1 = mid + halfLen * x, t2 = mid - halfLen * x;
            sum += w * halfLen * (exp(n * logCos(t1)) * max(cos(t1 - d), 0.0)
                               + exp(n * logCos(t2)) * max(cos(t2 - d), 0.0));
        }
    }
    return sum;
}

// s_h^n = (1 - c_h^2)^(n/2), accurate near s_h = 1 for n up to 1e4 (see log1mx).
float needleSinPow(float c, float s, float n) {
    float c2 = c * c;
    if (s <= 0.0) return 0.0;
    return exp(n * ((c2 < 0.5) ? 0.5 * log1mx(c2) : log(s)));
}

// R_s, seed Eq 3, exactly (not the seed's Eq 4 asymptote):
//   R_s = s_h^n / 2 * G(d),  d = unsigned angle between H_p and V_p, in [0, pi],
// which equals math-notes' incomplete-beta form (s_h^n/2)[cos d (W/2 + F(pi/2 - d))
// + sin^(n+2) d / (n+1)]. n = shininess in [1, 1e4]. Never negative, at most 1.
// L = -V leaves H undefined (the lit side faces away): 0. V along the axis: d = pi/2.
float needleSpecularNodes(vec3 L, vec3 V, vec3 axis, float shininess, int nodes) {
    vec3 sum = V + L;
    float len = length(sum);
    if (!(len > 1e-7)) return 0.0;
    vec3 H = sum / len;
    vec3 aH = cross(axis, H);
    float sH = length(aH);
    float shN = needleSinPow(dot(axis, H), sH, shininess);
    if (shN <= 0.0) return 0.0;
    vec3 dirH, dirV;
    bool hasH = directionOf(aH, dirH);
    bool hasV = directionOf(cross(axis, V), dirV);
    float d = (hasH && hasV) ? angleBetween(dirH, dirV) : HALF_PI;
    return clamp(0.5 * shN * needleSpecularLobe(d, shininess, nodes), 0.0, 1.0);
}

float needleSpecular(vec3 L, vec3 V, vec3 axis, float shininess) {
    return needleSpecularNodes(L, V, axis, shininess, 16);
}

// s_v R_s: what the cone integrates (seed Eq 8, whose middle member's s_l is a typo for s_v).
float needleSpecularWeighted(vec3 L, vec3 V, vec3 axis, float shininess) {
    return length(cross(axis, V)) * needleSpecular(L, V, axis, shininess);
}

// The seed's Eq 4, as printed (for comparison only): 1/2 s_h^n cos(alpha_H - alpha_V)
// sqrt(2 pi / n). Unclamped: negative when the highlight is past the terminator.
float needleSpecularSeed(vec3 L, vec3 V, vec3 axis, float shininess) {
    vec3 sum = V + L;
    float len = length(sum);
    if (!(len > 1e-7)) return 0.0;
    vec3 H = sum / len;
    vec3 aH = cross(axis, H);
    float shN = needleSinPow(dot(axis, H), length(aH), shininess);
    vec3 dirH, dirV;
    bool hasH = directionOf(aH, dirH);
    bool hasV = directionOf(cross(axis, V), dirV);
    float d = (hasH && hasV) ? angleBetween(dirH, dirV) : HALF_PI;
    return 0.5 * shN * cos(d) * sqrt(TWO_PI / shininess);
}

// Seed Eq 5 with the end caps (math-notes): the needle's area projected along V,
//   2 r l s_v + pi r^2 |c_v|   (world units squared).
float needleProjectedArea(vec3 V, vec3 axis, float radiusWorld, float lengthWorld) {
    return 2.0 * radiusWorld * lengthWorld * length(cross(axis, V))
         + PI * radiusWorld * radiusWorld * abs(dot(axis, V));
}

// Fraction of the pixel footprint (area pixelAreaWorld at the needle's distance) that the
// needle covers: projected area / pixel area while the needle fits in the pixel, and 1
// once it is as large as the pixel (it then covers the pixel, the seed's "totally covered"
// case reversed). A zero or negative pixel area counts as a covered pixel.
float needleOpacity(vec3 V, vec3 axis, float radiusWorld, float lengthWorld,
                    float pixelAreaWorld) {
    float area = needleProjectedArea(V, axis, radiusWorld, lengthWorld);
    if (!(pixelAreaWorld > 0.0)) return area > 0.0 ? 1.0 : 0.0;
    return clamp(area / pixelAreaWorld, 0.0, 1.0);
}

#endif // CONIFER_NEEDLE_GLSL
