#version 450 core
// Level 1 needles, and the trunk and branches at levels 1-3 (glsl/lod/strip.vert).
// A cylinder narrower than a pixel: the needle shader of seed §4.2.1 (lib/needle.glsl),
//   radiance = sum_suns E (kd/pi R_d + ks R_s) + kd skyAmbient <(1 + N.y)/2>,
//   alpha = projected area / strip area (seed Eq 5 with caps), the caps shaded as discs,
// which is level 0's pixel average over the same cylinder (docs/lod.md measures it).
// At least a pixel wide: level 0's per-pixel Phong on the cylinder's cross-section normal.
// Output premultiplied (blend ONE, ONE_MINUS_SRC_ALPHA), times vFade for cross-fades.
// uWoodPass: 0 draw everything; 1 only the opaque part (resolved wood's core); 2 the rest
// (thin wood, resolved wood's edges: the fraction of each pixel the branch covers).
// Wood faded (vFade < 1: the nearer level of a fade into level 4, whose volume holds its own
// wood) is never opaque: its resolved part is blended with the thin part, at its weight.
// (Drawn opaque at full weight it hid level 4's march behind it: auto across lim3 was RMSE
// 0.019 on a 48-px tree where level 4 alone moves by 0.0009, tests/lod/test_lod_tree.)
#include "lod/lod_prototype.glsl"
#include "lib/phong.glsl"
#include "lib/needle.glsl"
#include "lib/lod_shading.glsl"
#include "lib/shadow.glsl"
#include "lib/fragment_out.glsl"
#include "lib/sky_occlusion.glsl"
#include "lod/lod_overlap.glsl"
#include "lib/bark.glsl"

#ifndef ITEM_KIND
#define ITEM_KIND 0
#endif

in vec3 vPositionWorld;
in float vAcross;
in float vAlongWorld;
in float vCoverage;
flat in vec3 vAxisWorld;
flat in float vLengthWorld;
flat in float vRadiusWorld;
flat in float vResolved;
flat in vec3 vTint;
flat in float vScale;
flat in float vConeSpacingWorld;
#if SKY_OCCLUSION
in float vSkyVisible; // lib/sky_occlusion.glsl, from the strip's ends
#else
const float vSkyVisible = 1.0;
#endif
layout(location = 0) out vec4 outColor;

#ifndef uDiffuse // lod/lod_prototype.glsl: the prototype's record
uniform vec3 uDiffuse;
uniform vec3 uSpecular;
uniform float uShininess;
#endif
flat in float vFade; // the draw record's cross-fade weight (lod/lod_items.glsl)
uniform int uWoodPass;
#if ITEM_KIND == 1
in float vHeightTree;
in float vAcrossPixels; // wood: across the strip and the branch's width, pixels (strip.vert)
in float vWidthPixels;
#ifndef uBarkBand
uniform vec3 uBarkUpperDiffuse; // kd above uBarkBand.y (tree space, m); uDiffuse below .x
uniform vec2 uBarkBand;
#endif
#endif

void main() {
    vec3 axis = normalize(vAxisWorld);
    vec3 V = normalize(frame.eyeWorld.xyz - vPositionWorld);
#if ITEM_KIND == 1
    vec3 kd = barkDiffuseAt(uDiffuse, uBarkUpperDiffuse, uBarkBand, vHeightTree) * vTint;
#else
    vec3 kd = uDiffuse * vTint;
#endif
    bool resolved = vResolved > 0.5;
#if ITEM_KIND == 1
    // The wood's coverage across the strip (strip.vert): the fraction of this pixel's width
    // that the branch (width w, centred d pixels away) covers, box_w * box_1, which sums to w
    // over a row of pixel centres wherever the branch lies. The opaque pass draws the part
    // that covers whole pixels (resolved wood's core, with depth writes, unless faded), the
    // blended pass the rest: resolved wood's edges and all thin wood.
    float d = vAcrossPixels, w = vWidthPixels;
    float acrossFraction = clamp(min(d + 0.5 * w, 0.5) - max(d - 0.5 * w, -0.5), 0.0, 1.0);
    bool core = resolved && acrossFraction >= 1.0 && vFade >= 1.0;
    if ((uWoodPass == 1 && !core) || (uWoodPass == 2 && core)) discard;
#else
    bool opaque = resolved && vFade >= 1.0;
    if ((uWoodPass == 1 && !opaque) || (uWoodPass == 2 && opaque)) discard;
#endif
    vec4 sunVisible = sunVisibility(vPositionWorld, vec3(0.0));
    if (resolved) {
        if (vAlongWorld < 0.0 || vAlongWorld > vLengthWorld) discard;
        // The point of the cylinder under this fragment, at offset t of the radius across.
        vec3 across = cross(axis, V);
        float sv = length(across);
        vec3 N;
        if (sv > 1e-4) {
            across /= sv;
            vec3 eV = normalize(V - dot(V, axis) * axis);
#if ITEM_KIND == 1
            float t = clamp(d / max(0.5 * w, 1e-6), -1.0, 1.0); // the strip reaches half a pixel past the radius
#else
            float t = clamp(vAcross, -1.0, 1.0);
#endif
            N = t * across + sqrt(max(1.0 - t * t, 0.0)) * eV;
        } else {
            N = dot(V, axis) >= 0.0 ? axis : -axis; // end-on: the cap
        }
#if ITEM_KIND == 1
        float edge = acrossFraction; // 1 in the core
#else
        float edge = 1.0;
#endif
        outColor = finishFragment(vFade * edge * vec4(phongRadiance(N, V, kd, uSpecular, uShininess, sunVisible, vSkyVisible), 1.0));
        return;
    }
    vec3 radiance = lodNeedleRadiance(V, axis, kd, uSpecular, uShininess, sunVisible, vSkyVisible);
    // The end caps (seed Eq 5 neglects them; needleProjectedArea has them): the cap facing
    // the eye is a disc of normal +-axis and projected area pi r^2 |c_v|, shaded with level
    // 0's Phong. Per unit projected area the pixel's radiance is the area-weighted mean of
    // the lateral surface (Eq 1, 3) and the cap. At r/l = 0.01 the cap is 2 % of the area but,
    // where the lateral surface faces away from the light and the cap towards it, up to 30 %
    // of the diffuse light and all of the specular (tests/lod, test_lod_isolated).
    float cv = dot(V, axis);
    float lateralArea = 2.0 * vRadiusWorld * vLengthWorld * length(cross(axis, V));
#if ITEM_KIND == 1
    float capArea = 0.0; // a branch's segments show no caps (their coverage has none, strip.vert)
#else
    float capArea = PI * vRadiusWorld * vRadiusWorld * abs(cv);
#endif
    if (capArea > 0.0) {
        vec3 capRadiance = phongRadiance(cv >= 0.0 ? axis : -axis, V, kd, uSpecular, uShininess, sunVisible, vSkyVisible);
        radiance = (lateralArea * radiance + capArea * capRadiance) / (lateralArea + capArea);
    }
    float alpha = clamp(vCoverage, 0.0, 1.0);
#if ITEM_KIND == 1
    // Thin wood: the fraction across times the fraction of the strip's length that the
    // segment spans (vCoverage), so that the strip covers the segment's projected area (seed
    // Eq 5 without caps) in any pixel position.
    alpha = clamp(vCoverage * acrossFraction, 0.0, 1.0);
#endif
#if ITEM_KIND == 0
    // The needles of one twig overlap below the pixel (at their cones' apexes, across the
    // twig axis), which blending the strips as independent layers does not see: each strip's
    // alpha is scaled so that a twig's strips cover its explicit needles' union
    // (render::stripOverlapTable; measured on whole trees in tests/lod/test_lod_tree_error).
    float widthPixels = 2.0 * vRadiusWorld / (frame.viewport.z * length(frame.eyeWorld.xyz - vPositionWorld));
    alpha = clamp(alpha * stripOverlapScale(widthPixels), 0.0, 1.0);
#endif
    outColor = finishFragment(vFade * vec4(radiance * alpha, alpha));
}
