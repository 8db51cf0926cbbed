#version 450 core
// Level 4's proxies (lod/tree_proxy.glsl), once per tree before the volume draws: records
// [uFirstSlot, uFirstSlot + count), the count from a buffer (the GPU-driven frame's level-4
// draws, counters[0] of lod/gpu_lod.glsl, or the CPU path's run, render::TreeVolumePass).
// With uSplat, a tree of one pixel (lod/tree_splat.glsl) is splatted instead of drawn: its
// optical depth and light added to its pixel of the accumulation buffer, if its depth passes
// the frame's there, and its proxy marked not drawn (the GPU path leaves it out of the draw
// already: its record is flagged, clusterMaskOffset kTreeSplatRecord).
#include "lod/tree_volume.glsl"

// render::LodDrawRecord (lod/lod_items.glsl, whose other parts are the vertex stage's).
struct LodDrawRecord {
    uint instance;
    float fade;
    float woodFade;
    int clusterMaskOffset;
};
layout(std430, binding = 21) readonly buffer LodDraws { LodDrawRecord lodDraws[]; };
#include "lod/tree_proxy.glsl"
// The sky grid of the tree being splatted (lib/sky_occlusion.glsl).
int splatPrototype = 0;
#define uSkyPrototype splatPrototype
#include "lib/sky_occlusion.glsl"
#include "lod/tree_volume_light.glsl"
#include "lib/atmosphere.glsl"

layout(local_size_x = 64) in;
layout(std430, binding = 26) readonly buffer TreeProxyCount { uint treeProxyCount; };
uniform int uFirstSlot;
uniform int uSplat; // 1: splat the trees of one pixel (render::TreeVolumePass::beginSplats)
// The frame's depth so far (terrain, opaque wood; reversed Z: larger is nearer).
layout(binding = 17) uniform sampler2D uSplatDepth;
// cull_trees.comp's flag on a record whose tree it left out of the volume draw.
#define TREE_SPLAT_RECORD (-3)

// The box of this work group's pixels splatted (min x, min y, max x, max y).
shared uint groupBox[4];

// Tree `d` (proxy p, its one-pixel square) into the accumulation buffer: what
// lod/tree_volume.frag would have blended over its pixel, (α c, α) with α = w A / pixel (w the
// fade weight), aerial perspective applied (lib/fragment_out.glsl at the square's depth and the
// pixel's centre), as the optical depth τ = −ln(1 − α), α and α c.
void splatTree(LodDrawRecord d, TreeProxyGpu p) {
    vec2 low = p.corners01.xy, high = p.corners23.zw;
    ivec2 pixel = ivec2(floor(0.5 * (low + high)));
    ivec2 size = uSplatSize;
    if (any(lessThan(pixel, ivec2(0))) || any(greaterThanEqual(pixel, size))) return;
    float depth = p.depth.x / p.depth.y;
    if (!(depth > texelFetch(uSplatDepth, pixel, 0).r)) return; // GL_GREATER, as the raster's test
    // The square's whole coverage (one pixel: its spread, not clipped), clipped at 1 as the fragment's.
    float alpha = d.fade * min(p.depth.z * (high.x - low.x) * (high.y - low.y), 1.0);
    if (!(alpha > 0.0)) return;
    TreeInstanceGpu t = trees[d.instance];
    splatPrototype = int(treeVolumePrototypes[d.instance]);
    TreeVolumeRecord r = treeVolumeRecords[splatPrototype];
    vec3 centre = treeToWorld(t, r.sphere.xyz);
    vec3 toEye = frame.eyeWorld.xyz - centre;
    vec3 Vt = worldDirToTree(t, toEye / max(length(toEye), 1e-30));
    TreeVolumeLight l = treeVolumeLight(t, r, centre, Vt);
    float twigShare = texture(uOpacity, vec3(treeDirectionCoord(Vt), float(r.blocks.w))).g;
    // lod/tree_volume.frag's integrated square, premultiplied below.
    vec3 light = treeIntegratedLight(twigShare, l.twig, l.wood, l.twigSky, l.woodSky, skyVisibilityMean());
    vec4 c = vec4(alpha * min(light, vec3(TREE_SPLAT_MAX_LIGHT)), alpha);
#if ATMOSPHERE
    vec2 ndc = (vec2(pixel) + 0.5) / frame.viewport.xy * 2.0 - 1.0;
    vec4 world = frame.inverseViewProjection * vec4(ndc, depth, 1.0);
    c = aerialPerspective(c, world.xyz / world.w);
#endif
    float a = min(alpha, TREE_SPLAT_MAX_ALPHA);
    uint base = uint(TREE_SPLAT_WORDS) * (uint(pixel.y) * uint(size.x) + uint(pixel.x));
    atomicAdd(treeSplats[base], treeSplatFixed(-log(1.0 - a)));
    atomicAdd(treeSplats[base + 1u], treeSplatFixed(alpha));
    atomicAdd(treeSplats[base + 2u], treeSplatFixed(c.r));
    atomicAdd(treeSplats[base + 3u], treeSplatFixed(c.g));
    atomicAdd(treeSplats[base + 4u], treeSplatFixed(c.b));
    // The box: this work group's first (lod/tree_splat.glsl), one global atomic each per group.
    atomicMin(groupBox[0], uint(pixel.x));
    atomicMin(groupBox[1], uint(pixel.y));
    atomicMax(groupBox[2], uint(pixel.x));
    atomicMax(groupBox[3], uint(pixel.y));
}

void main() {
    if (gl_LocalInvocationIndex == 0u) {
        groupBox[0] = groupBox[1] = 0xffffffffu;
        groupBox[2] = groupBox[3] = 0u;
    }
    barrier();
    uint i = gl_GlobalInvocationID.x;
    if (i < treeProxyCount) {
        uint slot = uint(uFirstSlot) + i;
        LodDrawRecord d = lodDraws[slot];
        TreeProxyGpu p = treeVolumeProxy(d);
        if (uSplat != 0 && p.depth.w >= 0.0) {
            TreeInstanceGpu t = trees[d.instance];
            vec4 sphere = treeVolumeRecords[treeVolumePrototypes[d.instance]].sphere;
            if (d.clusterMaskOffset == TREE_SPLAT_RECORD || treeSplatted(treeSphereRadiusPx(t, sphere, frame.viewport.z))) {
                splatTree(d, p);
                p.depth.w = -1.0; // not drawn (lod/tree_volume.vert)
            }
        }
        treeProxies[slot] = p;
    }
    barrier();
    if (uSplat != 0 && gl_LocalInvocationIndex == 0u && groupBox[0] <= groupBox[2]) {
        atomicMin(treeSplatBox[0], groupBox[0]);
        atomicMin(treeSplatBox[1], groupBox[1]);
        atomicMax(treeSplatBox[2], groupBox[2]);
        atomicMax(treeSplatBox[3], groupBox[3]);
    }
}
