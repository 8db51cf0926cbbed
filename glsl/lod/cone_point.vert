#version 450 core
#if LOD_DRAW_PARAMETERS
#extension GL_ARB_shader_draw_parameters : require
#endif
// Level 2: a needle cone (seed §4.2.2) drawn as one point sprite over its projected
// footprint (a square of whole pixels around the cone's bounding sphere, at least one
// pixel): the level is used where a cone is slightly below a pixel. The cone is shaded once
// per vertex: front and back halves scaled to the footprint's area (needleConeCoverageScale),
// their light looked up in the prototype's table of needleConeHalfNodes (lib/cone.glsl,
// tabulated at start-up by lod/cone_table.comp), their opacity integrated exactly; the coverage is the needles' true union
// (a per-prototype table, coneUnion) and the light is composited front over back within it
// (coneCompositeUnion); the fragment stage only writes the premultiplied colour.
#include "lib/frame.glsl"
#include "lib/cone.glsl"
#include "lib/lod_shading.glsl"
#include "lod/lod_items.glsl"
#include "lod/cone_table.glsl"
#include "lod/lod_overlap.glsl"
#include "lod/crown_overlap.glsl"
#include "lib/shadow.glsl"
#include "lib/sky_occlusion.glsl"
#include "lib/atmosphere.glsl"

#ifndef CONE_NODES
#define CONE_NODES 8
#endif

struct ConeGpu {
    vec4 apex; // xyz apex on the twig axis (tree space), w its twig's cone count n
    vec4 axis; // xyz unit cone axis (the twig's), w the twig's cone spacing dh (tree space)
};
layout(std430, binding = 2) readonly buffer Items { ConeGpu items[]; };
layout(std430, binding = CONE_TABLE_BINDING) readonly buffer ConeTable { vec4 coneTable[]; };

// Trilinear lookup of (front diffuse, back diffuse, front specular, back specular) for
// light L, view V, cone axis `axis` (lod/cone_table.glsl).
vec4 coneTableLookup(vec3 L, vec3 V, vec3 axis) {
    float cv = clamp(dot(V, axis), -1.0, 1.0), cl = clamp(dot(L, axis), -1.0, 1.0);
    vec3 vp = V - cv * axis, lp = L - cl * axis;
    float lv = length(vp), ll = length(lp);
    // Azimuth of L from V about the axis; undefined (and irrelevant) when either is on it.
    float dAz = (lv > 1e-6 && ll > 1e-6) ? acos(clamp(dot(vp, lp) / (lv * ll), -1.0, 1.0)) : 0.0;
    vec3 x = coneTableCoord(acos(cv), acos(cl), dAz);
    ivec3 i0 = min(ivec3(x), ivec3(CONE_TABLE_VIEW - 2, CONE_TABLE_LIGHT - 2, CONE_TABLE_AZIMUTH - 2));
    vec3 t = x - vec3(i0);
    vec4 c00 = mix(coneTable[coneTableIndex(i0.x, i0.y, i0.z)], coneTable[coneTableIndex(i0.x + 1, i0.y, i0.z)], t.x);
    vec4 c10 = mix(coneTable[coneTableIndex(i0.x, i0.y + 1, i0.z)], coneTable[coneTableIndex(i0.x + 1, i0.y + 1, i0.z)], t.x);
    vec4 c01 = mix(coneTable[coneTableIndex(i0.x, i0.y, i0.z + 1)], coneTable[coneTableIndex(i0.x + 1, i0.y, i0.z + 1)], t.x);
    vec4 c11 = mix(coneTable[coneTableIndex(i0.x, i0.y + 1, i0.z + 1)], coneTable[coneTableIndex(i0.x + 1, i0.y + 1, i0.z + 1)], t.x);
    return mix(mix(c00, c10, t.y), mix(c01, c11, t.y), t.z);
}

// A half's opacity, int_half s_v dtheta (seed Eq 10 per unit l A): independent of the light,
// the same quadrature as needleConeHalfNodes (2 quarters, CONE_NODES points each; s_v is
// smooth inside a quarter).
float coneHalfOpacity(vec3 V, vec3 axis, float phi, bool front) {
    vec3 e1, e2;
    needleConeFrame(V, axis, e1, e2);
    float h0 = front ? -HALF_PI : HALF_PI;
    return needleConeQuadrature(2, V, V, axis, e1, e2, phi, 1.0, h0, h0 + HALF_PI, CONE_NODES)
         + needleConeQuadrature(2, V, V, axis, e1, e2, phi, 1.0, h0 + HALF_PI, h0 + PI, CONE_NODES);
}

#ifndef uDiffuse // lod/lod_prototype.glsl: the prototype's record
uniform vec3 uDiffuse;
uniform vec3 uSpecular;
uniform float uShininess;
uniform vec4 uNeedles; // N, r, l (tree space), phi (rad)
#endif

// Front over back with the cone's true union (replaces needleConeComposite, which treats
// the needles as independent over the sprite and so misses their own overlap: +92 % in side
// views, measured in tests/lod/test_lod_isolated). unionHalfUnits is the union in the
// halves' opacity unit (int s_v dtheta, caps included). The visible area is given to the front
// needles first, the rest to the back ones; where the union exceeds the lateral sum (caps,
// little overlap) the caps carry the mean lateral light.
ConeShading coneCompositeUnion(ConeShading f, ConeShading b, float unionHalfUnits, float scale) {
    float lateral = f.opacity + b.opacity;
    float wf, wb;
    if (unionHalfUnits >= lateral) {
        wf = wb = unionHalfUnits / max(lateral, 1e-30);
    } else if (unionHalfUnits >= f.opacity) {
        wf = 1.0;
        wb = (unionHalfUnits - f.opacity) / max(b.opacity, 1e-30);
    } else {
        wf = unionHalfUnits / max(f.opacity, 1e-30);
        wb = 0.0;
    }
    float coverage = scale * unionHalfUnits;
    // A cone larger than its sprite saturates: scale its light alike.
    float fix = coverage > 1.0 ? 1.0 / coverage : 1.0;
    ConeShading r;
    r.diffuse = fix * scale * (wf * f.diffuse + wb * b.diffuse);
    r.specular = fix * scale * (wf * f.specular + wb * b.specular);
    r.opacity = min(coverage, 1.0);
    return r;
}

flat out vec4 vColor;

void main() {
#if LOD_PROTOTYPES
    vLodPrototype = lodPrototypeIndex();
#endif
    uint id = lodItem();
    if (lodItemCulled(id)) {
        lodCullVertex();
        return;
    }
    TreeInstanceGpu tree = lodTree();
    ConeGpu c = items[id];
    float s = tree.positionScale.w;
    vec3 axis = treeDirToWorld(tree, c.axis.xyz);
    float l = uNeedles.z * s, r = uNeedles.y * s, phi = uNeedles.w;
    vec3 centre;
    float radius;
    lodConeSphere(treeToWorld(tree, c.apex.xyz), axis, l, phi, centre, radius);
    vec3 toEye = frame.eyeWorld.xyz - centre;
    float pixelWorld = frame.viewport.z * length(toEye);
    float sizePixels = max(1.0, ceil(2.0 * radius / max(pixelWorld, 1e-30)));
    gl_PointSize = sizePixels;
    vec3 V = normalize(toEye);
    // The sprite's sizePixels² pixels, each p² cos³θ of solid angle at the angle θ off the view
    // axis (p the pixel angle): the world footprint at the cone is (sizePixels p d)² cos³θ
    // (lib/frame.glsl frameOffAxisCos3; as level 4's small trees, lod/tree_volume.vert).
    float footprint = (sizePixels * pixelWorld) * (sizePixels * pixelWorld) * frameOffAxisCos3(V);
    float scale = needleConeCoverageScale(uNeedles.x, r, l, footprint);
    float unionHalfUnits = PI * coneUnion(dot(V, axis));

    vec3 kd = uDiffuse * tree.tintRotation.rgb;
    vec3 radiance = vec3(0.0);
    float opacity = 0.0;
    ConeShading f, b;
    vec4 sunVisible = sunVisibility(centre, vec3(0.0));
    f.opacity = coneHalfOpacity(V, axis, phi, true);
    b.opacity = coneHalfOpacity(V, axis, phi, false);
    for (int i = 0; i < frame.counts.x; ++i) {
        vec3 L = frame.sunDirToLight[i].xyz;
        vec4 t = coneTableLookup(L, V, axis);
        f.diffuse = t.x;
        b.diffuse = t.y;
        f.specular = t.z;
        b.specular = t.w;
        ConeShading m = coneCompositeUnion(f, b, unionHalfUnits, scale);
        opacity = m.opacity;
        vec3 reflected = kd * ((1.0 / PI) * m.diffuse);
#if LOD_SPECULAR
        reflected += uSpecular * m.specular;
#endif
        radiance += sunVisible[i] * frame.sunRadiance[i].rgb * reflected;
    }
    if (frame.counts.x == 0) {
        opacity = min(scale * unionHalfUnits, 1.0);
    }
    radiance += kd * frame.skyAmbient.rgb * lodConeSkyFactor(V, axis, phi) * opacity
#if SKY_OCCLUSION
                * skyVisibilityNeedles(c.apex.xyz, c.axis.xyz, uNeedles.z, phi) // over the cone's needles
#endif
        ;
    // The cones of one twig overlap each other (render::twigOverlapTable): the twig's union
    // is U times the sum of its cones' unions. Sprites blend as independent layers: where k
    // of them overlap, alpha a' each gives 1 - (1 - a')^k, so a' is chosen to make that the
    // twig's true union there, U k a. k: the sprites of the twig covering one point, the
    // sprite side S over the cones' projected spacing dh s_v (all n at most, 1 at least).
    float cv = dot(V, axis);
    float n = max(c.apex.w, 1.0);
    float U = twigUnionFraction(n, c.axis.w / uNeedles.z, cv, phi);
    float side = sizePixels * pixelWorld;
    float k = clamp(n * side / (n * c.axis.w * s * sqrt(max(1.0 - cv * cv, 0.0)) + side), 1.0, n);
    float target = min(U * k * opacity, 0.999);
    float alphaEach = 1.0 - pow(1.0 - target, 1.0 / k);
    // The twigs of the crown overlap each other more than independent layers (edge-on
    // whorls, render/crown_overlap.hpp): every sprite's alpha scaled by the crown table.
    float crown = crownOverlapScaleWorld(V, tree.tintRotation.a, pixelWorld / max(s * uNeedles.z * sin(phi), 1e-30));
    float g = opacity > 0.0 ? crown * alphaEach / opacity : 0.0;
    vColor = lodDraw().fade * g * vec4(radiance, opacity);
#if ATMOSPHERE && !SHADOW_CASTER
    vColor = aerialPerspective(vColor, centre); // one cone, one fog value (lod/cone_point.frag)
#endif
    gl_Position = frame.viewProjection * vec4(centre, 1.0);
}
