#version 450 core
#if LOD_DRAW_PARAMETERS
#extension GL_ARB_shader_draw_parameters : require
#endif
// Level 2, a needle cone larger than a few pixels (seed §4.2.2; the sprite of
// lod/cone_point.* stands for cones below a pixel, where the level is meant to be used): a
// quad facing the eye over the cone's bounding sphere, whose fragments intersect the eye ray
// with the cone itself (lod/cone_resolved.frag). Drawn indexed as lod/strip.vert's strips.
#include "lib/frame.glsl"
#include "lib/shading_common.glsl"
#define LOD_VERTICES_PER_ITEM 4
#include "lod/lod_items.glsl"
#include "lib/sky_occlusion.glsl"

struct ConeGpu {
    vec4 apex; // xyz apex on the twig axis (tree space), w its twig's cone count n
    vec4 axis; // xyz unit cone axis (the twig's), w the twig's cone spacing dh (tree space)
};
layout(std430, binding = 2) readonly buffer Items { ConeGpu items[]; };

#ifndef uNeedles // lod/lod_prototype.glsl: the prototype's record
uniform vec4 uNeedles; // N, r, l (tree space), phi (rad)
#endif

flat out vec3 vApexWorld;
flat out vec3 vAxisWorld;
flat out float vScale;
flat out vec3 vTint;
flat out float vFade; // the record's cross-fade weight (lod/lod_items.glsl)
#if SKY_OCCLUSION
flat out float vSkyVisible; // the sky's visibility through the crown over the cone's needles
#endif

void main() {
#if LOD_PROTOTYPES
    vLodPrototype = lodPrototypeIndex();
#endif
    vFade = lodDraw().fade;
    uint id = lodItem();
    if (lodItemCulled(id)) {
        lodCullVertex();
        return;
    }
    TreeInstanceGpu tree = lodTree();
    float s = tree.positionScale.w;
    vAxisWorld = treeDirToWorld(tree, items[id].axis.xyz);
    vApexWorld = treeToWorld(tree, items[id].apex.xyz);
    vScale = s;
    vTint = tree.tintRotation.rgb;
#if SKY_OCCLUSION
    vSkyVisible = skyVisibilityNeedles(items[id].apex.xyz, items[id].axis.xyz, uNeedles.z, uNeedles.w);
#endif
    float l = uNeedles.z * s, phi = uNeedles.w;
    vec3 centre;
    float radius;
    lodConeSphere(vApexWorld, vAxisWorld, l, phi, centre, radius);
    vec3 toEye = frame.eyeWorld.xyz - centre;
    float d = length(toEye);
    int corner = lodStripCorner();
    vec2 c = vec2((corner & 1) == 1 ? 1.0 : -1.0, corner >= 2 ? 1.0 : -1.0);
    if (d < 1.2 * radius) {
        // The eye is at the cone: the whole image, every fragment tests its own ray.
        gl_Position = vec4(c, 0.5, 1.0);
        return;
    }
    // The eye's tangent cone to the sphere cuts the plane through the centre normal to the
    // view ray in a circle of radius r d / sqrt(d^2 - r^2): a quad around it holds the
    // sphere's silhouette; half a pixel more for the rasteriser's pixel centres.
    vec3 V = toEye / d;
    vec3 b1, b2;
    orthonormalBasis(V, b1, b2);
    float h = radius * d / sqrt(d * d - radius * radius) + frame.viewport.z * d;
    gl_Position = frame.viewProjection * vec4(centre + h * (c.x * b1 + c.y * b2), 1.0);
}
