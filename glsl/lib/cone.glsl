// Level 2 of the hierarchy: the analytic shader of a needle cone (seed §4.2.2).
// N needles of length l and radius r leave the branch at angle phi to the cone axis a_c:
//   a(theta) = cos phi a_c + sin phi (cos theta e1 + sin theta e2),
// with e1 along V's projection on the plane normal to a_c (theta_V = 0). The front half is
// theta in [-pi/2, pi/2], the back half theta in [pi/2, 3pi/2].
//
// needleConeHalf returns, per unit l*A and per half (seed Eq 6, 8, 10 divided by l*A):
//   diffuse  = int_half s_v R_d dtheta,  specular = int_half s_v R_s dtheta,
//   opacity  = int_half s_v dtheta.
// The half's pixel fraction of a quantity X is (N r l / (pi S_pix)) * int_half s_v X dtheta
// (math-notes; the seed's A int l s_v dtheta is a length): see needleConeCoverageScale.
// The integrals are Gauss-Legendre quadratures of the exact needle forms (needle.glsl),
// split at every kink of the integrand, and for the specular restricted to, and split at,
// the highlight lobes of the cone (where s_h^n > e^-20). docs/shading.md gives the
// measured accuracy and why the seed's closed forms (Eq 7, 9, 11) are not used.
#ifndef CONIFER_CONE_GLSL
#define CONIFER_CONE_GLSL

#include "lib/needle.glsl"

struct ConeShading {
    float diffuse;
    float specular;
    float opacity;
};

// The cone's frame: e1 along V's projection (a_c x V) x a_c; below |a_c x V| = 1e-6 that
// direction is float noise, and any perpendicular is taken (seen along its axis the cone's
// front/back split is arbitrary; their sum is not).
void needleConeFrame(vec3 V, vec3 coneAxis, out vec3 e1, out vec3 e2) {
    vec3 w = cross(coneAxis, V);
    if (length(w) > 1e-6) {
        e2 = normalize(w);
        e1 = cross(e2, coneAxis);
    } else {
        orthonormalBasis(coneAxis, e1, e2);
    }
}

vec3 needleAxisOnCone(vec3 coneAxis, vec3 e1, vec3 e2, float phi, float theta) {
    return cos(phi) * coneAxis + sin(phi) * (cos(theta) * e1 + sin(theta) * e2);
}

// Which of the three integrands: 0 diffuse, 1 specular, 2 opacity.
float needleConeIntegrand(int which, vec3 L, vec3 V, vec3 axis, float shininess) {
    if (which == 0) return needleDiffuseWeighted(L, V, axis);
    if (which == 1) return needleSpecularWeighted(L, V, axis, shininess);
    return length(cross(axis, V));
}

// Gauss-Legendre (`nodes` points) of one integrand over theta in [a, b].
float needleConeQuadrature(int which, vec3 L, vec3 V, vec3 coneAxis, vec3 e1, vec3 e2,
                           float phi, float shininess, float a, float b, int nodes) {
    if (!(b > a)) return 0.0;
    float mid = 0.5 * (a + b), halfLen = 0.5 * (b - a);
    float sum = 0.0;
    for (int i = 0; i < nodes / 2; ++i) {
        float x, w;
        gaussLegendreNode(nodes, i, x, w);
        sum += w * (needleConeIntegrand(which, L, V, needleAxisOnCone(coneAxis, e1, e2, phi, mid + halfLen * x), shininess)
                  + needleConeIntegrand(which, L, V, needleAxisOnCone(coneAxis, e1, e2, phi, mid - halfLen * x), shininess));
    }
    return sum * halfLen;
}

// theta mapped into [lo, lo + 2 pi).
float wrapAngle(float theta, float lo) {
    return lo + mod(theta - lo, TWO_PI);
}

// Integral over the quarter [q0, q0 + pi/2], split at the kinks k1, k2 that fall inside.
float needleConeQuarter(int which, vec3 L, vec3 V, vec3 coneAxis, vec3 e1, vec3 e2, float phi,
                        float shininess, float q0, float k1, float k2, int nodes) {
    float q1 = q0 + HALF_PI;
    float a = wrapAngle(k1, q0), b = wrapAngle(k2, q0);
    a = (a > q0 && a < q1) ? a : q1;
    b = (b > q0 && b < q1) ? b : q1;
    float lo = min(a, b), hi = max(a, b);
    return needleConeQuadrature(which, L, V, coneAxis, e1, e2, phi, shininess, q0, lo, nodes)
         + needleConeQuadrature(which, L, V, coneAxis, e1, e2, phi, shininess, lo, hi, nodes)
         + needleConeQuadrature(which, L, V, coneAxis, e1, e2, phi, shininess, hi, q1, nodes);
}

// Specular over the half [h0, h0 + pi], restricted to the lobes. With c_h(theta) = a.H
// = p + q cos(theta - theta_H), s_h^n < e^-20 wherever c_h^2 > C^2 = 1 - exp(-40/n), so only
// |theta - theta_H| in [beta_lo, beta_hi] contributes; each lobe is split at its peak
// (c_h = 0, |theta - theta_H| = beta0 = acos(-p/q), where Eq 9's Laplace step sits) and
// the half is split at theta = 0 and pi (s_v's kinks when a = +-V). Near the caustic
// (beta0 -> 0 or pi, phi_H -> pi/2 +- phi) the lobe's interval adapts to its quartic shape,
// so the result stays finite and accurate there.
float needleConeSpecularHalf(vec3 L, vec3 V, vec3 coneAxis, vec3 e1, vec3 e2, float phi,
                             float shininess, float h0, int nodes) {
    vec3 sum = V + L;
    float len = length(sum);
    if (!(len > 1e-7)) return 0.0;
    vec3 H = sum / len;
    float hx = dot(H, e1), hy = dot(H, e2);
    float p = cos(phi) * dot(H, coneAxis);
    float q = sin(phi) * length(vec2(hx, hy));
    float C2 = 1.0 - exp(-40.0 / shininess);
    float C = sqrt(C2);
    float betaLo = 0.0, betaPeak = 0.0, betaHi = PI;
    float thetaH = safeAtan2(hy, hx, 0.0);
    if (C < 1.0) {
        if (q < 1e-6) {
            if (abs(p) >= C) return 0.0;   // c_h is constant and outside the lobe
        } else {
            betaLo = safeAcos((C - p) / q);
            betaHi = safeAcos((-C - p) / q);
            if (!(betaHi > betaLo)) return 0.0;
        }
    }
    betaPeak = (q < 1e-6) ? 0.5 * (betaLo + betaHi) : clamp(safeAcos(-p / q), betaLo, betaHi);
    float total = 0.0;
    // Four pieces of lobe (two per side of theta_H), each intersected with the two quarters
    // of the half, the piece shifted by -2pi, 0, 2pi.
    for (int piece = 0; piece < 4; ++piece) {
        float u0 = (piece == 0) ? betaLo : (piece == 1) ? betaPeak : (piece == 2) ? -betaPeak : -betaHi;
        float u1 = (piece == 0) ? betaPeak : (piece == 1) ? betaHi : (piece == 2) ? -betaLo : -betaPeak;
        if (!(u1 > u0)) continue;
        for (int quarter = 0; quarter < 2; ++quarter) {
            float q0 = h0 + float(quarter) * HALF_PI, q1 = q0 + HALF_PI;
            for (int shift = -1; shift <= 1; ++shift) {
                float a = max(thetaH + u0 + float(shift) * TWO_PI, q0);
                float b = min(thetaH + u1 + float(shift) * TWO_PI, q1);
                total += needleConeQuadrature(1, L, V, coneAxis, e1, e2, phi, shininess, a, b, nodes);
            }
        }
    }
    return total;
}

// All three integrals over one half with `nodes`-point rules per piece (4, 8 or 16).
ConeShading needleConeHalfNodes(vec3 L, vec3 V, vec3 coneAxis, float phi, float shininess,
                                bool front, int nodes) {
    coneAxis = normalize(coneAxis);
    vec3 e1, e2;
    needleConeFrame(V, coneAxis, e1, e2);
    float h0 = front ? -HALF_PI : HALF_PI;
    // Kinks: s_v R_d is not smooth where a = +-V (theta = 0, pi, the quarter ends) or a = +-L
    // (theta = theta_L or theta_L + pi).
    float thetaL = safeAtan2(dot(L, e2), dot(L, e1), 0.0);
    ConeShading result;
    result.diffuse = 0.0;
    result.opacity = 0.0;
    for (int quarter = 0; quarter < 2; ++quarter) {
        float q0 = h0 + float(quarter) * HALF_PI;
        result.diffuse += needleConeQuarter(0, L, V, coneAxis, e1, e2, phi, shininess, q0,
                                            thetaL, thetaL + PI, nodes);
        result.opacity += needleConeQuadrature(2, L, V, coneAxis, e1, e2, phi, shininess, q0,
                                               q0 + HALF_PI, nodes);
    }
    result.specular = needleConeSpecularHalf(L, V, coneAxis, e1, e2, phi, shininess, h0, nodes);
    return result;
}

// The renderer's default: 8-point rules per piece (accuracy in docs/shading.md).
ConeShading needleConeHalf(vec3 L, vec3 V, vec3 coneAxis, float phi, float shininess, bool front) {
    return needleConeHalfNodes(L, V, coneAxis, phi, shininess, front, 8);
}

ConeShading needleConeFull(vec3 L, vec3 V, vec3 coneAxis, float phi, float shininess) {
    ConeShading f = needleConeHalf(L, V, coneAxis, phi, shininess, true);
    ConeShading b = needleConeHalf(L, V, coneAxis, phi, shininess, false);
    ConeShading r;
    r.diffuse = f.diffuse + b.diffuse;
    r.specular = f.specular + b.specular;
    r.opacity = f.opacity + b.opacity;
    return r;
}

// Converts the per-unit integrals to pixel fractions: N r l / (pi S_pix), with S_pix the
// pixel footprint (world units squared) at the cone's distance.
float needleConeCoverageScale(float needleCount, float radiusWorld, float lengthWorld,
                              float pixelAreaWorld) {
    return needleCount * radiusWorld * lengthWorld / (PI * max(pixelAreaWorld, 1e-30));
}

// Front over back in one pixel. Both halves project onto the same footprint, so the back is
// seen through the front's holes: with alpha = min(1, scale * opacity),
//   radiance fraction = scale * X_front + (1 - alpha_front) * scale * X_back,
//   coverage          = alpha_front + (1 - alpha_front) * alpha_back,
// which treats the front needles as spread uniformly over the footprint (independent
// overlap); measured against ray-cast explicit needles in docs/shading.md. The result is in
// pixel fractions (diffuse, specular: radiance / light intensity times coverage).
ConeShading needleConeComposite(ConeShading front, ConeShading back, float coverageScale) {
    float alphaFront = clamp(coverageScale * front.opacity, 0.0, 1.0);
    float alphaBack = clamp(coverageScale * back.opacity, 0.0, 1.0);
    // A half whose nominal coverage exceeds 1 saturates: scale its radiance alike.
    float fixFront = (coverageScale * front.opacity > 1.0) ? alphaFront / (coverageScale * front.opacity) : 1.0;
    float fixBack = (coverageScale * back.opacity > 1.0) ? alphaBack / (coverageScale * back.opacity) : 1.0;
    float seen = 1.0 - alphaFront;
    ConeShading r;
    r.diffuse = coverageScale * (front.diffuse * fixFront + seen * back.diffuse * fixBack);
    r.specular = coverageScale * (front.specular * fixFront + seen * back.specular * fixBack);
    r.opacity = alphaFront + seen * alphaBack;
    return r;
}

// --- The seed's closed forms, kept for comparison (per unit l*A, front half) -------------
// Eq 11 as printed: pi cos phi cos phi_V - 2 sin phi sin phi_V (wrong: on the axis it gives
// pi cos phi instead of pi sin phi, and goes negative in side views).
float needleConeOpacitySeed(vec3 V, vec3 coneAxis, float phi) {
    float phiV = safeAcos(dot(V, coneAxis));
    return PI * cos(phi) * cos(phiV) - 2.0 * sin(phi) * sin(phiV);
}

// Eq 9 corrected (math-notes): the Laplace step around each highlight peak
// theta_H +- acos(-cot phi cot phi_H) in the half, with its Jacobian:
//   sum_peaks 1/2 (2 pi / n) (V.H) / sqrt(sin^2 phi - cos^2 phi_H).
// Diverges at the caustic phi_H -> pi/2 +- phi; capped at 1e6 to stay finite.
float needleConeSpecularSeed(vec3 L, vec3 V, vec3 coneAxis, float phi, float shininess, bool front) {
    vec3 sum = V + L;
    float len = length(sum);
    if (!(len > 1e-7)) return 0.0;
    vec3 H = sum / len;
    vec3 e1, e2;
    needleConeFrame(V, coneAxis, e1, e2);
    float cH = dot(H, coneAxis);
    float sH = length(vec2(dot(H, e1), dot(H, e2)));
    float jac2 = sin(phi) * sin(phi) - cH * cH;
    if (!(jac2 > 0.0) || sH <= 0.0) return 0.0;
    float thetaH = atan(dot(H, e2), dot(H, e1));
    float beta0 = safeAcos(-cos(phi) * cH / (sin(phi) * sH));
    float total = 0.0;
    for (int s = 0; s < 2; ++s) {
        float theta = wrapAngle(thetaH + (s == 0 ? beta0 : -beta0), -PI);
        bool inFront = abs(theta) <= HALF_PI;
        if (inFront == front) total += 0.5 * (TWO_PI / shininess) * dot(V, H) / sqrt(jac2);
    }
    return min(total, 1e6);
}

#endif // CONIFER_CONE_GLSL
