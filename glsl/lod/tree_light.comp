#version 450 core
// Level 4's light table, once per prototype (render/lod_tree.cpp): per node (cos θ_V,
// cos θ_L, azimuth between them about +Y; lib/tree.glsl treeLightCoord), the light per
// covered area of the prototype's twigs and wood for unit coefficients and a unit sun,
//   (twig diffuse, twig specular, wood diffuse, wood specular)
// (diffuse without the 1/π of kd/π), each element weighted by its coverage C(V) and turned
// by TREE_TURNS angles about +Y (the table's symmetrisation about the trunk). Twigs: level
// 3's width average (lib/twig.glsl, 4 chords, no self-shadowing) over its opacity; wood:
// the needle shader on the bark (Eq 1, 3).
#define TWIG_SELF_SHADOWING 0
#include "lib/twig.glsl"
#include "lod/tree_elements.glsl"

#ifndef TREE_TURNS
#define TREE_TURNS 4
#endif

layout(local_size_x = 32) in;
layout(std430, binding = 2) readonly buffer Elements { TreeElementGpu elements[]; }; // a sample of them
layout(std430, binding = 3) writeonly buffer Result { vec4 result[]; };
uniform int uCount;
uniform ivec3 uSize;          // nodes in cos θ_V, cos θ_L, azimuth
uniform float uNeedleShininess;
uniform float uBarkShininess;

vec3 turnY(vec3 d, float a) { return vec3(cos(a) * d.x + sin(a) * d.z, d.y, -sin(a) * d.x + cos(a) * d.z); }

void main() {
    int idx = int(gl_GlobalInvocationID.x);
    if (idx >= uSize.x * uSize.y * uSize.z) return;
    int iv = idx % uSize.x, il = (idx / uSize.x) % uSize.y, ia = idx / (uSize.x * uSize.y);
    float cv = -1.0 + 2.0 * float(iv) / float(uSize.x - 1), cl = -1.0 + 2.0 * float(il) / float(uSize.y - 1);
    float az = PI * float(ia) / float(uSize.z - 1);
    float sv = sqrt(max(1.0 - cv * cv, 0.0)), sl = sqrt(max(1.0 - cl * cl, 0.0));
    vec3 V = vec3(sv, cv, 0.0), L = vec3(sl * cos(az), cl, sl * sin(az));
    vec4 sum = vec4(0.0);
    vec2 weight = vec2(0.0);
    for (int i = 0; i < uCount; ++i) {
        TreeElementGpu e = elements[i];
        for (int k = 0; k < TREE_TURNS; ++k) {
            e.axisKind.xyz = turnY(elements[i].axisKind.xyz, 2.0 * PI * (float(k) + 0.5) / float(TREE_TURNS));
            float c = treeElementCoverage(e, V);
            if (!(c > 0.0)) continue;
            vec3 a = e.axisKind.xyz;
            if (e.axisKind.w > 0.5) {
                sum.zw += c * vec2(needleDiffuse(L, V, a), needleSpecular(L, V, a, uBarkShininess));
                weight.y += c;
            } else {
                TwigParams p = twigParams(uNeedles.x, uNeedles.y, uNeedles.z, uNeedles.w, e.params.y, uNeedleShininess);
                TwigShading t = twigShadeWidthAveragedNodes(L, V, a, p, 4);
                if (!(t.opacity > 0.0)) continue;
                sum.xy += c * vec2(t.diffuse, t.specular) / t.opacity;
                weight.x += c;
            }
        }
    }
    result[idx] = vec4(sum.xy / max(weight.x, 1e-30), sum.zw / max(weight.y, 1e-30));
}
