// Helpers of the LOD passes (glsl/lod/): the sky term of the needle-based levels, and a
// cheaper width average of the twig shader. The needle, cone and twig functions themselves
// are lib/needle.glsl, lib/cone.glsl, lib/twig.glsl, used as they are.
//
// Light convention (docs/trees.md, level 0's lib/phong.glsl): a sun's sunRadiance is the
// irradiance E on a surface facing it; the sky adds kd · skyAmbient · (1 + N.y)/2 per surface
// point, times the sky's visibility through the crown (lib/sky_occlusion.glsl; 1 without
// `lights.sky.occlusion`). Every level averages that same expression over what it represents,
// so a tree keeps its colour when its level changes.
#ifndef CONIFER_LOD_SHADING_GLSL
#define CONIFER_LOD_SHADING_GLSL

#include "lib/frame.glsl"
#include "lib/phong.glsl"
#include "lib/needle.glsl"
#include "lib/shading_common.glsl"

#ifndef LOD_SPECULAR
#define LOD_SPECULAR 1
#endif

// (1 + N.y)/2 averaged over the visible lateral surface of a cylinder of unit axis `axis`,
// weighted by projected area (as R_d, seed Eq 1): with N = cos t e_v + sin t e_u and weight
// s_v cos t over t in [-pi/2, pi/2], the mean normal is (pi/4) e_v, e_v the unit projection
// of V on the plane normal to the axis. V along the axis: no lateral surface is seen, 1/2.
float lodNeedleSkyFactor(vec3 V, vec3 axis) {
    vec3 vPerp = V - dot(V, axis) * axis;
    float sv = length(vPerp);
    float ey = sv > 1e-6 ? vPerp.y / sv : 0.0;
    return 0.5 + 0.5 * (PI / 4.0) * ey;
}

// The light of a needle of unit axis `axis` per unit of its projected lateral area (the level-1
// needle shader, seed Eq 1, 3): sum_suns E (kd/pi R_d + ks R_s) + kd skyAmbient <(1 + N.y)/2>,
// sun i's E times sunVisible[i] (lib/shadow.glsl), the sky's times skyVisible.
vec3 lodNeedleRadiance(vec3 V, vec3 axis, vec3 kd, vec3 ks, float shininess, vec4 sunVisible, float skyVisible) {
    vec3 radiance = kd * frame.skyAmbient.rgb * lodNeedleSkyFactor(V, axis) * skyVisible;
    for (int i = 0; i < frame.counts.x; ++i) {
        vec3 L = frame.sunDirToLight[i].xyz;
        vec3 reflected = kd * (PHONG_INV_PI * needleDiffuse(L, V, axis));
#if LOD_SPECULAR
        reflected += ks * needleSpecular(L, V, axis, shininess);
#endif
        radiance += sunVisible[i] * frame.sunRadiance[i].rgb * reflected;
    }
    return radiance;
}

// The same averaged over the N needles of a cone (azimuths theta, 8-point midpoint rule),
// each weighted by its projected area s_v as in seed Eq 6 and 10.
float lodConeSkyFactor(vec3 V, vec3 coneAxis, float phi) {
    vec3 e1, e2;
    orthonormalBasis(coneAxis, e1, e2);
    float sum = 0.0, weight = 0.0;
    for (int k = 0; k < 8; ++k) {
        float theta = (float(k) + 0.5) * (TWO_PI / 8.0);
        vec3 a = cos(phi) * coneAxis + sin(phi) * (cos(theta) * e1 + sin(theta) * e2);
        float sv = length(cross(a, V));
        sum += sv * lodNeedleSkyFactor(V, a);
        weight += sv;
    }
    return weight > 0.0 ? sum / weight : 0.5;
}

#endif
