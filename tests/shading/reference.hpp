#pragma once
// Brute-force references for the needle and needle-cone shaders, in double precision:
// adaptive Gauss-Legendre quadrature of each defining integral (seed Eq 1, 3, 6, 8, 10),
// split at every kink (terminators N.L = 0, N.H = 0, visibility edge N.V = 0, the lobe peak).
// Independent of the GLSL: nothing here shares code or closed forms with glsl/lib/.
#include <glm/glm.hpp>

#include <algorithm>
#include <cmath>
#include <functional>
#include <vector>

namespace conifer::shading_ref {

using Vec = glm::dvec3;
constexpr double kPi = 3.14159265358979323846;

inline double gl16(const std::function<double(double)>& f, double a, double b) {
    static const double x[8] = {0.0950125098376374, 0.2816035507792589, 0.4580167776572274,
                                0.6178762444026438, 0.7554044083550030, 0.8656312023878318,
                                0.9445750230732326, 0.9894009349916499};
    static const double w[8] = {0.1894506104550685, 0.1826034150449236, 0.1691565193950025,
                                0.1495959888165767, 0.1246289712555339, 0.0951585116824928,
                                0.0622535239386479, 0.0271524594117541};
    const double m = 0.5 * (a + b), h = 0.5 * (b - a);
    double s = 0;
    for (int i = 0; i < 8; ++i) s += w[i] * (f(m + h * x[i]) + f(m - h * x[i]));
    return s * h;
}

// Adaptive bisection until two levels agree to `absTol` (or depth runs out).
inline double adaptive(const std::function<double(double)>& f, double a, double b, double whole,
                       double absTol, int depth) {
    const double m = 0.5 * (a + b);
    const double left = gl16(f, a, m), right = gl16(f, m, b);
    if (depth <= 0 || std::abs(left + right - whole) <= absTol) return left + right;
    return adaptive(f, a, m, left, 0.5 * absTol, depth - 1) +
           adaptive(f, m, b, right, 0.5 * absTol, depth - 1);
}

// Integral of f over [a, b] split at the sorted `breaks` inside it.
inline double integrate(const std::function<double(double)>& f, double a, double b,
                        std::vector<double> breaks, double absTol = 1e-13, int depth = 18) {
    breaks.push_back(a);
    breaks.push_back(b);
    std::sort(breaks.begin(), breaks.end());
    double total = 0;
    for (size_t i = 0; i + 1 < breaks.size(); ++i) {
        const double lo = std::max(a, breaks[i]), hi = std::min(b, breaks[i + 1]);
        if (hi > lo) total += adaptive(f, lo, hi, gl16(f, lo, hi), absTol, depth);
    }
    return total;
}

struct NeedleFrame {
    Vec u, w; // N(alpha) = cos(alpha) u + sin(alpha) w, orthonormal, both normal to the axis
};

inline NeedleFrame frameFor(const Vec& axisIn) {
    // Unit in double: a normal off unit by 6e-8 would change (N.H)^n by n * 6e-8.
    const Vec axis = glm::normalize(axisIn);
    const Vec helper = std::abs(axis.x) < 0.6 ? Vec(1, 0, 0) : Vec(0, 1, 0);
    const Vec u = glm::normalize(glm::cross(axis, helper));
    return {u, glm::cross(axis, u)};
}

// Azimuth in the needle frame of X's projection, and the break points alpha_x +- pi/2
// (where N.X changes sign), folded into [0, 2pi).
inline void addTerminators(const NeedleFrame& f, const Vec& x, std::vector<double>& breaks,
                           bool withPeak = false) {
    const double ax = std::atan2(glm::dot(x, f.w), glm::dot(x, f.u));
    for (double b : {ax - kPi / 2, ax + kPi / 2, ax}) {
        if (b == ax && !withPeak) continue;
        double t = std::fmod(b, 2 * kPi);
        if (t < 0) t += 2 * kPi;
        breaks.push_back(t);
    }
}

inline Vec normalAt(const NeedleFrame& f, double alpha) {
    return std::cos(alpha) * f.u + std::sin(alpha) * f.w;
}

// Numerators of Eq 1 and Eq 3 per unit r l: int (N.X)+ (N.V)+ d alpha over the lateral
// surface. The denominator int (N.V)+ d alpha is 2 s_v, so these are 2 s_v R.
inline double needleDiffuseNumerator(const Vec& L, const Vec& V, const Vec& axis) {
    const NeedleFrame f = frameFor(axis);
    std::vector<double> br;
    addTerminators(f, L, br);
    addTerminators(f, V, br);
    auto g = [&](double a) {
        const Vec n = normalAt(f, a);
        return std::max(glm::dot(n, L), 0.0) * std::max(glm::dot(n, V), 0.0);
    };
    return integrate(g, 0, 2 * kPi, br);
}

inline Vec halfVector(const Vec& L, const Vec& V) {
    const Vec s = L + V;
    const double len = glm::length(s);
    return len > 0 ? s / len : Vec(0);
}

inline double needleSpecularNumerator(const Vec& L, const Vec& V, const Vec& axis, double n) {
    const Vec H = halfVector(L, V);
    if (glm::length(H) == 0) return 0;
    const NeedleFrame f = frameFor(axis);
    std::vector<double> br;
    addTerminators(f, H, br, true);
    addTerminators(f, V, br);
    auto g = [&](double a) {
        const Vec nn = normalAt(f, a);
        const double nh = glm::dot(nn, H);
        return nh > 0 ? std::pow(nh, n) * std::max(glm::dot(nn, V), 0.0) : 0.0;
    };
    // The lobe is ~1/sqrt(n) wide: break it around the peak too.
    const double ah = std::atan2(glm::dot(H, f.w), glm::dot(H, f.u));
    for (double k : {-8.0, -4.0, -2.0, -1.0, 1.0, 2.0, 4.0, 8.0}) {
        double t = std::fmod(ah + k / std::sqrt(n), 2 * kPi);
        br.push_back(t < 0 ? t + 2 * kPi : t);
    }
    return integrate(g, 0, 2 * kPi, br, 1e-15);
}

inline double sv(const Vec& V, const Vec& axis) {
    return glm::length(glm::cross(glm::normalize(axis), V));
}

// s_v R_d and s_v R_s (Eq 1, 3 times s_v) and R_d, R_s.
inline double needleDiffuseWeighted(const Vec& L, const Vec& V, const Vec& a) {
    return 0.5 * needleDiffuseNumerator(L, V, a);
}
inline double needleSpecularWeighted(const Vec& L, const Vec& V, const Vec& a, double n) {
    return 0.5 * needleSpecularNumerator(L, V, a, n);
}

// Cone frame as the shader defines it (e1 along V's projection); a(theta).
struct ConeFrame {
    Vec axis, e1, e2;
};
inline ConeFrame coneFrame(const Vec& V, const Vec& axisIn) {
    const Vec axis = glm::normalize(axisIn);
    const Vec w = glm::cross(axis, V);
    if (glm::length(w) < 1e-6) {
        const NeedleFrame f = frameFor(axis);
        return {axis, f.u, f.w};
    }
    const Vec e2 = glm::normalize(w);
    return {axis, glm::cross(e2, axis), e2};
}
inline Vec coneNeedleAxis(const ConeFrame& c, double phi, double theta) {
    return std::cos(phi) * c.axis + std::sin(phi) * (std::cos(theta) * c.e1 + std::sin(theta) * c.e2);
}

// Exact reduced needle specular for the cone reference: s_v R_s = s_v s_h^n G(d) / 2 with
// G(d) = int_{d - pi/2}^{pi/2} cos^n t cos(t - d) dt, integrated adaptively (this reduction
// is checked against needleSpecularNumerator in the Cpu tests).
inline double reducedSpecularWeighted(const Vec& L, const Vec& V, const Vec& aIn, double n) {
    const Vec a = glm::normalize(aIn);
    const Vec H = halfVector(L, V);
    const Vec aH = glm::cross(a, H), aV = glm::cross(a, V);
    const double sh = glm::length(aH), s_v = glm::length(aV);
    if (sh == 0 || s_v == 0) return 0;
    const double d = std::atan2(glm::length(glm::cross(aH, aV)), glm::dot(aH, aV));
    auto g = [&](double t) { return std::pow(std::cos(t), n) * std::max(std::cos(t - d), 0.0); };
    const double w = 1 / std::sqrt(n);
    std::vector<double> br{0, -w, w, -4 * w, 4 * w};
    const double G = integrate(g, std::max(d - kPi / 2, -kPi / 2), kPi / 2, br, 1e-14, 14);
    return 0.5 * s_v * std::pow(sh, n) * G;
}

inline double reducedDiffuseWeighted(const Vec& L, const Vec& V, const Vec& a) {
    const Vec aL = glm::cross(a, L), aV = glm::cross(a, V);
    const double s_v = glm::length(aV), s_l = glm::length(aL);
    if (s_v == 0 || s_l == 0) return 0;
    const double D = std::atan2(glm::length(glm::cross(aV, aL)), glm::dot(aV, aL));
    return 0.25 * s_v * s_l * (std::sin(D) + (kPi - D) * std::cos(D));
}

// Per unit l A over one half: int s_v R_d, int s_v R_s, int s_v d theta (Eq 6, 8, 10).
struct ConeRef {
    double diffuse, specular, opacity;
};

inline ConeRef coneHalf(const Vec& L, const Vec& V, const Vec& axis, double phi, double n,
                        bool front) {
    const ConeFrame c = coneFrame(V, axis);
    const double h0 = front ? -kPi / 2 : kPi / 2, h1 = h0 + kPi;
    std::vector<double> br;
    auto addAngle = [&](double t) {
        for (int k = -2; k <= 2; ++k) br.push_back(t + 2 * kPi * k);
    };
    addAngle(0);
    addAngle(kPi);
    const double thL = std::atan2(glm::dot(L, c.e2), glm::dot(L, c.e1));
    addAngle(thL);
    addAngle(thL + kPi);
    // Highlight peaks: c_h(theta) = p + q cos(theta - theta_H) = 0, and a few lobe widths
    // around them.
    const Vec H = halfVector(L, V);
    const double hx = glm::dot(H, c.e1), hy = glm::dot(H, c.e2);
    const double p = std::cos(phi) * glm::dot(H, c.axis), q = std::sin(phi) * std::hypot(hx, hy);
    const double thH = std::atan2(hy, hx);
    addAngle(thH);
    addAngle(thH + kPi);
    std::vector<double> spec = br;
    if (q > 0 && std::abs(p / q) <= 1) {
        const double b0 = std::acos(-p / q);
        for (double s : {-1.0, 1.0})
            for (double k : {0.0, -0.5, 0.5, -1.0, 1.0, -2.0, 2.0, -4.0, 4.0, -8.0, 8.0}) {
                const double t = thH + s * b0 + k / std::sqrt(n) / std::max(q, 1e-3);
                for (int m = -2; m <= 2; ++m) spec.push_back(t + 2 * kPi * m);
            }
    }
    auto diff = [&](double t) { return reducedDiffuseWeighted(L, V, coneNeedleAxis(c, phi, t)); };
    auto spe = [&](double t) { return reducedSpecularWeighted(L, V, coneNeedleAxis(c, phi, t), n); };
    auto opa = [&](double t) { return sv(V, coneNeedleAxis(c, phi, t)); };
    return {integrate(diff, h0, h1, br, 1e-10, 10), integrate(spe, h0, h1, spec, 1e-10, 10),
            integrate(opa, h0, h1, br, 1e-10, 10)};
}

} // namespace conifer::shading_ref
