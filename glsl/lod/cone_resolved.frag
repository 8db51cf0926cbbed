#version 450 core
// Level 2, a needle cone larger than a few pixels: the eye ray of this fragment meets the
// cone (apex A, unit axis a, half angle phi, slant length l) at most twice, in front and at
// the back. At a point at slant s from the apex the cone's N needles (radius r) cover the
// surface fraction f = N r / (pi s sin phi) (N widths 2r on a circumference 2 pi s sin phi);
// seen along V a patch of surface shrinks by |n.V| while the needle on it, a cylinder of
// axis T (the direction from the apex), keeps its width: the pixel's coverage is
//   alpha = min(1, f |T x V| / |n.V|),
// which integrated over the cone's image is N 2 r l <|T x V|>, the needles' own projected
// area (seed Eq 5, 10). The light there is the needle shader of that needle (seed Eq 1, 3),
// as at level 1; front over back. Premultiplied, times vFade; depth of the nearer hit.
#include "lod/lod_prototype.glsl"
#include "lib/frame.glsl"
#include "lib/phong.glsl"
#include "lib/needle.glsl"
#include "lib/lod_shading.glsl"
#include "lib/shadow.glsl"
#include "lib/fragment_out.glsl"
#include "lib/sky_occlusion.glsl"

flat in vec3 vApexWorld;
flat in vec3 vAxisWorld;
flat in float vScale;
flat in vec3 vTint;
#if SKY_OCCLUSION
flat in float vSkyVisible;
#else
const float vSkyVisible = 1.0;
#endif
layout(location = 0) out vec4 outColor;

#ifndef uDiffuse // lod/lod_prototype.glsl: the prototype's record
uniform vec3 uDiffuse;
uniform vec3 uSpecular;
uniform float uShininess;
uniform vec4 uNeedles; // N, r, l (tree space), phi (rad)
#endif
flat in float vFade; // the draw record's cross-fade weight (lod/lod_items.glsl)

// One hit: its distance along the ray, coverage and (unpremultiplied) radiance.
struct ConeHit {
    float t;
    float alpha;
    vec3 radiance;
};

ConeHit shadeHit(float t, vec3 eye, vec3 D, vec3 kd) {
    float N = uNeedles.x, r = uNeedles.y * vScale, phi = uNeedles.w;
    vec3 q = eye + t * D - vApexWorld;
    float slant = max(length(q), 1e-6 * uNeedles.z * vScale);
    vec3 T = q / slant;
    vec3 V = -D;
    float h = dot(q, vAxisWorld);
    float tanPhi = tan(phi);
    // Normal of the cone x^2 + y^2 = (z tan phi)^2: the gradient (radial, -z tan^2 phi).
    vec3 n = normalize(q - h * vAxisWorld - vAxisWorld * (h * tanPhi * tanPhi));
    float f = N * r / (PI * slant * sin(phi));
    ConeHit hit;
    hit.t = t;
    hit.alpha = min(1.0, f * length(cross(T, V)) / max(abs(dot(n, V)), 1e-4));
    hit.radiance = lodNeedleRadiance(V, T, kd, uSpecular, uShininess, sunVisibility(eye + t * D, vec3(0.0)), vSkyVisible);
    return hit;
}

void main() {
    vec2 ndc = 2.0 * gl_FragCoord.xy / frame.viewport.xy - 1.0;
#if SHADOW_CASTER
    // The sun's orthographic view (render/shadow_pass): the parallel ray through this texel,
    // from its points on the near and far planes (reversed Z: 1 near). The sun's nominal eye,
    // 100 km away, would cost the quadratic below all its precision (the shadow flickered).
    vec4 pNear = frame.inverseViewProjection * vec4(ndc, 1.0, 1.0);
    vec4 pFar = frame.inverseViewProjection * vec4(ndc, 0.0, 1.0);
    vec3 eye = pNear.xyz / pNear.w;
    vec3 D = normalize(pFar.xyz / pFar.w - eye);
#else
    vec4 p = frame.inverseViewProjection * vec4(ndc, 0.5, 1.0);
    vec3 eye = frame.eyeWorld.xyz;
    vec3 D = normalize(p.xyz / p.w - eye);
#endif

    // |q x a|^2 = (q.a)^2 tan^2 phi on the cone, q = eye + t D - A: a quadratic in t.
    float phi = uNeedles.w, l = uNeedles.z * vScale;
    float c2 = cos(phi) * cos(phi);
    vec3 o = eye - vApexWorld;
    float da = dot(D, vAxisWorld), oa = dot(o, vAxisWorld);
    float A = da * da - c2, B = 2.0 * (da * oa - dot(D, o) * c2), C = oa * oa - dot(o, o) * c2;
    float roots[2];
    int count = 0;
    if (abs(A) < 1e-7) {
        if (abs(B) > 0.0) roots[count++] = -C / B;
    } else {
        float disc = B * B - 4.0 * A * C;
        if (disc < 0.0) discard;
        // The stable pair (no cancellation between -B and the root).
        float qq = -0.5 * (B + (B >= 0.0 ? 1.0 : -1.0) * sqrt(disc));
        float t0 = qq / A, t1 = abs(qq) > 0.0 ? C / qq : t0;
        roots[0] = min(t0, t1);
        roots[1] = max(t0, t1);
        count = 2;
    }
    vec3 kd = uDiffuse * vTint;
    float hMax = l * cos(phi);
    vec4 colour = vec4(0.0); // premultiplied, front to back
    float nearest = -1.0;
    for (int i = 0; i < count; ++i) {
        float t = roots[i];
        if (!(t > 0.0)) continue;
        // Only the nappe the needles are on, up to their tips.
        float h = oa + t * da;
        if (h < 0.0 || h > hMax) continue;
        ConeHit hit = shadeHit(t, eye, D, kd);
        colour += (1.0 - colour.a) * vec4(hit.alpha * hit.radiance, hit.alpha);
        if (nearest < 0.0) nearest = t;
    }
    if (nearest < 0.0 || colour.a <= 0.0) discard;
    vec4 clip = frame.viewProjection * vec4(eye + nearest * D, 1.0);
    gl_FragDepth = clip.z / clip.w;
    outColor = finishFragment(vFade * colour);
}
