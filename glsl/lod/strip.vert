#version 450 core
#if LOD_DRAW_PARAMETERS
#extension GL_ARB_shader_draw_parameters : require
#endif
// Levels 1-3: a cylinder (a needle, a wood segment or a twig's volume) drawn as a strip
// facing the eye, over the cylinder's projected silhouette and never narrower than one
// pixel. ITEM_KIND: 0 needle (NeedleGpu), 1 wood segment (SegmentGpu), 2 twig (TwigGpu).
// Drawn indexed, 4 vertices per item (lod/lod_items.glsl): corner c = lodStripCorner() is
// (end c >> 1, side c & 1). The fragment stage gets the fraction of the strip that the true
// cylinder covers (vCoverage: projected area, seed Eq 5 with caps, over the strip's area), so
// summed over the strip's pixels the coverage is the cylinder's own.
#include "lib/frame.glsl"
#include "lib/needle.glsl"
#define LOD_VERTICES_PER_ITEM 4
#include "lod/lod_items.glsl"
#include "lib/sky_occlusion.glsl"

#ifndef ITEM_KIND
#define ITEM_KIND 0
#endif

#if ITEM_KIND == 0
struct NeedleGpu {
    vec4 baseLength;      // xyz base (tree space, m), w length
    vec4 directionRadius; // xyz unit direction, w radius
};
layout(std430, binding = 2) readonly buffer Items { NeedleGpu items[]; };
#elif ITEM_KIND == 1
struct SegmentGpu {
    vec4 baseLength;     // xyz base, w length
    vec4 axisRadiusBase; // xyz unit axis, w radius at the base
    vec4 radiusTop;      // x radius at the top
};
layout(std430, binding = 2) readonly buffer Items { SegmentGpu items[]; };
#else
struct TwigGpu {
    vec4 baseLength;  // xyz base of the twig axis, w axis length n dh
    vec4 axisSpacing; // xyz unit axis, w cone spacing dh
};
layout(std430, binding = 2) readonly buffer Items { TwigGpu items[]; };
#ifndef uTwigRadius // lod/lod_prototype.glsl: the prototype's record
uniform float uTwigRadius; // R = l sin(phi), tree space
#endif
// A twig narrower than a pixel is shaded here, once per vertex (lod/twig_strip.frag).
#include "lod/twig_light.glsl"
#include "lod/crown_overlap.glsl"
out vec4 vTwigLight;
out float vTwigGain;
out float vCrownScale; // unresolved: lod/crown_overlap.glsl at this end
flat out float vTipWorld; // resolved: the last cone's needles past the axis, l cos(phi) - dh/2
out float vChordDepthScale; // resolved: the chords' depth scale at this end (lod/twig_light.glsl)
#endif

out vec3 vPositionWorld;
out float vAcross;            // -1 .. 1 across the strip, along cross(axis, V)
out float vAlongWorld;        // position along the axis from the base (world units)
out float vCoverage;          // cylinder area / strip area, <= 1
flat out vec3 vAxisWorld;
flat out float vLengthWorld;
flat out float vRadiusWorld;  // mean radius (the caps' shading weight)
flat out float vResolved;     // 1: at least a pixel wide, drawn at its true width
flat out vec3 vTint;
flat out float vScale;        // instance scale
flat out float vConeSpacingWorld;
flat out float vFade;         // the record's cross-fade weight (lod/lod_items.glsl)
#if SKY_OCCLUSION
out float vSkyVisible; // the sky's visibility through the crown at this end
#if ITEM_KIND == 2
flat out vec2 vSkyEnds; // twig: S over the cones at the base (x) and the top (y)
#endif
#else
float vSkyVisible;     // 1: no varying without occlusion
#endif
#if ITEM_KIND == 1
uniform int uWoodPass; // lod/needle_strip.frag: 1, the opaque wood (only of unfaded draws)
out float vHeightTree; // tree-space height, for the bark's colour (lib/bark.glsl)
out float vAcrossPixels; // wood: offset from the axis across the strip, pixels
out float vWidthPixels;  // wood: the branch's width 2r, pixels
#endif

void main() {
#if LOD_PROTOTYPES
    vLodPrototype = lodPrototypeIndex();
#endif
    TreeInstanceGpu tree = lodTree();
#if ITEM_KIND == 1
    vFade = lodDraw().woodFade; // < 1 only for a level fading into level 4 (its own wood)
#else
    vFade = lodDraw().fade;
#endif
    uint id = lodItem();
    if (lodItemCulled(id)) {
        lodCullVertex();
        return;
    }
#if ITEM_KIND == 0
    vec3 baseTree = items[id].baseLength.xyz, axisTree = items[id].directionRadius.xyz;
    float lenTree = items[id].baseLength.w;
    float r0Tree = items[id].directionRadius.w, r1Tree = r0Tree;
    vConeSpacingWorld = 0.0;
#elif ITEM_KIND == 1
    vec3 baseTree = items[id].baseLength.xyz, axisTree = items[id].axisRadiusBase.xyz;
    float lenTree = items[id].baseLength.w;
    float r0Tree = items[id].axisRadiusBase.w, r1Tree = items[id].radiusTop.x;
    vConeSpacingWorld = 0.0;
#else
    vec3 baseTree = items[id].baseLength.xyz, axisTree = items[id].axisSpacing.xyz;
    float lenTree = items[id].baseLength.w;
    float r0Tree = uTwigRadius, r1Tree = uTwigRadius;
    vConeSpacingWorld = items[id].axisSpacing.w * tree.positionScale.w;
#endif
    float s = tree.positionScale.w;
    vec3 axis = treeDirToWorld(tree, axisTree);
    vec3 p0 = treeToWorld(tree, baseTree);
    float len = lenTree * s;
    vec3 p1 = p0 + axis * len;
    vec3 eye = frame.eyeWorld.xyz;
    vec3 V = normalize(eye - 0.5 * (p0 + p1));

    // Strip frame: `across` normal to the axis and to V, `along` the axis projected on the
    // image plane. Seen along its axis a cylinder is a disc: any frame normal to V.
    vec3 across = cross(axis, V);
    float sv = length(across);
    vec3 b2;
    if (sv > 1e-4) across /= sv;
    else orthonormalBasis(V, across, b2);
    vec3 along = cross(V, across);

    int corner = lodStripCorner();
    bool top = corner >= 2;
    float side = (corner & 1) == 1 ? 1.0 : -1.0;
    vec3 pe = top ? p1 : p0;
    float re = (top ? r1Tree : r0Tree) * s;
    float rMid = 0.5 * (r0Tree + r1Tree) * s;
    float pixelWorld = frame.viewport.z * length(eye - pe);
    float pixelWorldMid = frame.viewport.z * length(eye - 0.5 * (p0 + p1));
    vResolved = (rMid >= 0.5 * pixelWorldMid) ? 1.0 : 0.0;
    // Widened to half a pixel each side (one pixel across), and the ends dilated alike, so
    // a cylinder seen end-on (sv -> 0) still covers its disc.
    float hw = max(re, 0.5 * pixelWorld);
    float ext = hw;
#if ITEM_KIND == 1
    // Wood: the strip reaches half a pixel past the branch's silhouette each side, and the
    // fragment stage covers the fraction of each pixel that the branch covers (box_w * box_1
    // across, w the width 2r in pixels: 0 at the strip's edges, and a row of pixel centres a
    // pixel apart sums to w in any position). A strip one pixel wide at alpha w (thin wood)
    // or an opaque strip of the branch's width put the coverage on one or two pixel centres
    // of a row with where its edges fell: at one sample a pixel, a trunk on the image's centre
    // line, 1-2 px wide, covered twice its width. Thin wood: no end dilation (no caps to show
    // end-on, and dilated ends of a branch's consecutive segments blended over each other).
    hw = re + 0.5 * pixelWorld;
    ext = vResolved > 0.5 ? hw : 0.0;
    vAcrossPixels = side * hw / pixelWorld;
    vWidthPixels = 2.0 * re / pixelWorld;
#endif
#if ITEM_KIND == 2
    // A resolved twig: the last cone's needles reach l cos(phi) past its apex, (n - 1/2) dh
    // along the axis (forest/twig.cpp), so the strip goes on past the cylinder's top
    // (lod/twig_strip.frag spreads the twig's union over the cylinder and this tip).
    vTipWorld = max(uNeedles.z * s * cos(uNeedles.w) - 0.5 * vConeSpacingWorld, 0.0);
    if (top && vResolved > 0.5) ext = max(ext, vTipWorld * sv);
#endif
    vec3 p = pe + side * hw * across + (top ? ext : -ext) * along;

#if ITEM_KIND == 1
    // A branch is a chain of segments: a segment's caps lie against its neighbours (or inside
    // the parent branch), so only its lateral surface shows (seed Eq 5 without the caps).
    float area = 2.0 * re * len * sv;
#else
    float area = needleProjectedArea(V, axis, re, len);
#endif
    float stripArea = 2.0 * hw * (len * sv + 2.0 * ext);
    vCoverage = clamp(area / max(stripArea, 1e-30), 0.0, 1.0);
#if ITEM_KIND == 1
    // Thin wood: the fraction of the strip's length that the segment spans (the fragment
    // stage gives the fraction across).
    if (vResolved < 0.5) vCoverage = len * sv / max(len * sv + 2.0 * ext, 1e-30);
#endif
    vAcross = side;
    // A step d along `along` is a step d / s_v along the axis (in projection).
    vAlongWorld = (top ? len : 0.0) + (top ? ext : -ext) / max(sv, 1e-4);
    vAxisWorld = axis;
    vLengthWorld = len;
    vRadiusWorld = rMid;
    vTint = tree.tintRotation.rgb;
    vScale = s;
    vPositionWorld = p;
#if ITEM_KIND == 1
    vHeightTree = top ? baseTree.y + lenTree * axisTree.y : baseTree.y;
#endif
#if ITEM_KIND == 2
    // Over the needles of a cone at each end (lib/sky_occlusion.glsl), as levels 0-2 take it.
    // Both ends at every vertex: a resolved strip's vertices lie past the covered span by
    // unequal dilations (R / s_v below, the tip above), so lod/twig_strip.frag interpolates
    // over the covered span itself; the unresolved strips keep the per-end varying.
    float skyBase = skyVisibilityNeedles(baseTree, axisTree, uNeedles.z, uNeedles.w);
    float skyTop = skyVisibilityNeedles(baseTree + axisTree * lenTree, axisTree, uNeedles.z, uNeedles.w);
    vSkyVisible = top ? skyTop : skyBase;
#if SKY_OCCLUSION
    vSkyEnds = vec2(skyBase, skyTop);
#endif
#else
    vSkyVisible = skyVisibility(top ? baseTree + axisTree * lenTree : baseTree);
#endif
#if ITEM_KIND == 2
    vTwigLight = vec4(0.0);
    vTwigGain = 0.0;
    vCrownScale = 1.0;
    vChordDepthScale = 1.0;
#if !TWIG_SELF_SHADOWING
    // Resolved: the twig's union over the strip, in its chords' optical depth (V at this end).
    if (vResolved > 0.5)
        vChordDepthScale =
            lodTwigResolvedDepthScale(normalize(eye - pe), axis, len, vTipWorld, vConeSpacingWorld, s);
#endif
    if (vResolved < 0.5) {
        // V at this end of the twig: the strip interpolates the light between its two ends.
        vec3 Ve = normalize(eye - pe);
        vTwigLight = lodTwigLight(Ve, axis, 0.0, false, 1.0, s, vConeSpacingWorld, uDiffuse * vTint,
                                  sunVisibility(pe, vec3(0.0)), vSkyVisible);
        vTwigGain = lodTwigUnionGain(Ve, axis, len, vConeSpacingWorld, s, vTwigLight.a);
        // The crown's twigs overlap in a correlated way below the pixel (edge-on whorls).
        vCrownScale = crownOverlapScaleWorld(Ve, tree.tintRotation.a, pixelWorld / max(s * uTwigRadius, 1e-30));
    }
#endif
    gl_Position = frame.viewProjection * vec4(p, 1.0);
}
