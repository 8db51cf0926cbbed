// Shared constants and numerically safe helpers for the needle -> cone -> twig shaders.
// #version-less: #include "lib/shading_common.glsl" after the #version line.
#ifndef CONIFER_SHADING_COMMON_GLSL
#define CONIFER_SHADING_COMMON_GLSL

const float PI = 3.14159265358979;
const float TWO_PI = 6.28318530717959;
const float HALF_PI = 1.57079632679490;

float safeAcos(float x) { return acos(clamp(x, -1.0, 1.0)); }
float safeAsin(float x) { return asin(clamp(x, -1.0, 1.0)); }
float safeSqrt(float x) { return sqrt(max(x, 0.0)); }

// atan(y, x) is undefined in GLSL when both are zero; callers pass `fallback` for that case.
float safeAtan2(float y, float x, float fallback) {
    return (abs(x) + abs(y) > 0.0) ? atan(y, x) : fallback;
}

// Divides a vector by its largest component, so that angles between such vectors can be
// taken with atan(|u x w|, u.w) without squaring tiny lengths into denormals (s_v ~ 1e-20).
// Returns false for the zero vector (no direction).
bool directionOf(vec3 u, out vec3 dir) {
    float m = max(max(abs(u.x), abs(u.y)), abs(u.z));
    dir = (m > 0.0) ? u / m : vec3(0.0);
    return m > 0.0;
}

// Unsigned angle in [0, pi] between two non-zero vectors, stable for tiny and near-parallel ones.
float angleBetween(vec3 u, vec3 w) {
    return safeAtan2(length(cross(u, w)), dot(u, w), HALF_PI);
}

// Any unit vector orthogonal to the unit vector n (Duff et al. 2017, branchless ONB).
void orthonormalBasis(vec3 n, out vec3 b1, out vec3 b2) {
    float s = (n.z >= 0.0) ? 1.0 : -1.0;
    float a = -1.0 / (s + n.z);
    float b = n.x * n.y * a;
    b1 = vec3(1.0 + s * n.x * n.x * a, s * b, -s * n.x);
    b2 = vec3(b, s + n.y * n.y * a, -n.y);
}

// log(1 - x) for x in [0, 1], accurate in relative terms for small x, where log(1.0 - x)
// in float loses everything below 6e-8 (and (N.H)^n = exp(n/2 log(1 - c_h^2)) needs the
// exponent to 1e-9 at n = 1e4).
float log1mx(float x) {
    if (x < 0.05) {
        // Taylor series to x^7: truncation below 0.05^8/8 / 0.05 ~ 1e-10 relative.
        return -x * (1.0 + x * (1.0 / 2.0 + x * (1.0 / 3.0 + x * (1.0 / 4.0 + x * (1.0 / 5.0
                    + x * (1.0 / 6.0 + x * (1.0 / 7.0)))))));
    }
    return (x < 1.0) ? log(1.0 - x) : -1e30;
}

// log(cos t) for |t| <= pi/2, relatively accurate near t = 0 (cos^n t = exp(n log cos t)
// for n up to 1e4 needs the exponent to ~1e-9 absolute there).
float logCos(float t) {
    float t2 = t * t;
    if (t2 < 0.25) {
        // log cos t = -t^2/2 - t^4/12 - t^6/45 - 17 t^8/2520 - 31 t^10/14175 - 691 t^12/467775
        return -t2 * (0.5 + t2 * (1.0 / 12.0 + t2 * (1.0 / 45.0 + t2 * (17.0 / 2520.0
                    + t2 * (31.0 / 14175.0 + t2 * (691.0 / 467775.0))))));
    }
    float c = cos(t);
    return (c > 0.0) ? log(c) : -1e30;
}

// Gauss-Legendre rules on [-1, 1], symmetric: node i in [0, count/2) is +-x, weight w.
const float GL4_X[2] = float[2](0.3399810435848563, 0.8611363115940526);
const float GL4_W[2] = float[2](0.6521451548625461, 0.3478548451374538);
const float GL8_X[4] = float[4](0.1834346424956498, 0.5255324099163290, 0.7966664774136267,
                                0.9602898564975363);
const float GL8_W[4] = float[4](0.3626837833783620, 0.3137066458778873, 0.2223810344533745,
                                0.1012285362903763);
const float GL16_X[8] = float[8](0.0950125098376374, 0.2816035507792589, 0.4580167776572274,
                                 0.6178762444026438, 0.7554044083550030, 0.8656312023878318,
                                 0.9445750230732326, 0.9894009349916499);
const float GL16_W[8] = float[8](0.1894506104550685, 0.1826034150449236, 0.1691565193950025,
                                 0.1495959888165767, 0.1246289712555339, 0.0951585116824928,
                                 0.0622535239386479, 0.0271524594117541);

// Node pair i (0 <= i < count/2) of the count-point rule, count in {4, 8, 16}.
void gaussLegendreNode(int count, int i, out float x, out float w) {
    if (count <= 4) { x = GL4_X[i]; w = GL4_W[i]; }
    else if (count <= 8) { x = GL8_X[i]; w = GL8_W[i]; }
    else { x = GL16_X[i]; w = GL16_W[i]; }
}

#endif // CONIFER_SHADING_COMMON_GLSL
