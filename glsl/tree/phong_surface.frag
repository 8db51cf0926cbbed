#version 450 core
// Per-pixel Phong of a tree surface (needles or wood), lib/phong.glsl; the tree's tint
// multiplies the diffuse colour; the sky's visibility through the crown (lib/sky_occlusion.glsl)
// comes from the vertices. TREE_BARK 1 (the wood): the diffuse colour by height.
#include "lib/phong.glsl"
#include "lib/bark.glsl"
#include "lib/shadow.glsl"
#include "lib/fragment_out.glsl"
#include "lib/sky_occlusion.glsl"

#ifndef TREE_BARK
#define TREE_BARK 0
#endif

in vec3 vPositionWorld;
in vec3 vNormalWorld;
flat in vec3 vTint;
#if SKY_OCCLUSION
in float vSkyVisible;
#else
const float vSkyVisible = 1.0;
#endif
layout(location = 0) out vec4 outColor;

uniform vec3 uDiffuse;   // kd
uniform vec3 uSpecular;  // ks
uniform float uShininess; // n
#if TREE_BARK
in float vHeightTree;
uniform vec3 uBarkUpperDiffuse; // kd above uBarkBand.y (tree space, m); uDiffuse below .x
uniform vec2 uBarkBand;
#endif

void main() {
    vec3 N = normalize(vNormalWorld);
    vec3 V = normalize(frame.eyeWorld.xyz - vPositionWorld);
    vec4 sunVisible = sunVisibility(vPositionWorld, N);
#if TREE_BARK
    vec3 kd = barkDiffuseAt(uDiffuse, uBarkUpperDiffuse, uBarkBand, vHeightTree);
#else
    vec3 kd = uDiffuse;
#endif
    outColor = finishFragment(vec4(phongRadiance(N, V, kd * vTint, uSpecular, uShininess, sunVisible, vSkyVisible), 1.0));
}
