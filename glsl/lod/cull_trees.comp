#version 450 core
// GPU-driven level frames, step 1 (lod/gpu_lod.glsl): per tree the frustum test, the level
// choice and its cross-fade, the order bucket and level 2's sprites or resolved cones; each
// a port of the CPU path's (render::FrameRenderer::drawTreesLod, render::chooseLevel,
// render::LodPass::coneResolved) on the same inputs, the limits in double precision as
// there, so both choose the same trees at the same levels. The constants come from C++ as
// uniforms (kProxyReachPixels, kResolvedConePixels, orderBucketDirections): one source.
// Invocation i: tree i, draw ids 2i and 2i + 1, its keys in slots 2i and 2i + 1 (the key
// buffer is cleared to all ones before: an unused slot stays all ones; lod/sort_draws.comp
// compacts them away), its draws counted.
#include "lib/frame.glsl"
#include "tree/tree_instances.glsl"
#include "lod/gpu_lod.glsl"
#include "lod/tree_splat.glsl"

layout(local_size_x = 64) in;

// Per instance, resident: the bounding sphere in world space (centre, radius: computed once
// by render::treePointToWorld, as the CPU path computes it) and the prototype.
layout(std430, binding = 11) readonly buffer TreeSpheres { vec4 treeSpheres[]; };
layout(std430, binding = 19) readonly buffer TreePrototypes { uint treePrototypes[]; };

uniform vec4 uFrustum[6];
uniform int uForcedLevel;   // 1-4, or 0 for auto
uniform double uFadeBand;
uniform int uWholeTrees;    // level 4 has its tables (else drawn at level 3, as LodPass does)
uniform float uProxyReachPixels;
uniform float uResolvedConePixels;
uniform vec3 uBucketDirections[26];
// Level 4's trees of one pixel splatted (lod/tree_splat.glsl; render::TreeVolumePass): their
// draws flagged and keyed first in their group (as if 2^64 times farther), where
// lod/build_draws.comp leaves them out of the volume draw.
uniform int uSplat;

// render::chooseLevel.
struct LodChoice { int nearLevel; int farLevel; float weightFar; };

LodChoice chooseLevel(double d, dvec3 lim, double fadeBand) {
    double band = clamp(fadeBand, 0.0lf, 1.0lf);
    // Level k on [end[k - 2], end[k - 1]): level 4 from lim3 (none without it), never before
    // lim1; level 3 up to lim3, so lim3 below lim2 leaves it no range; empty ranges skipped.
    bool noLim3 = lim.z <= 0.0lf;
    double lim3 = noLim3 ? 0.0lf : max(lim.z, lim.x);
    double lim2 = max(lim.y, lim.x);
    if (!noLim3) lim2 = min(lim2, lim3);
    double end[3] = double[3](lim.x, lim2, lim3);
    int level = 1;
    // end[2] is lim3, or none (level 3 to infinity); level 4's end is always none.
    while (level < 4 && (level < 3 || !noLim3) && d >= end[level - 1]) ++level;
    LodChoice c = LodChoice(level, level, 0.0);
    if (level == 4 || (level == 3 && noLim3)) return c;
    double limit = end[level - 1];
    int next = level + 1;
    while (next < 4 && !((next == 3 && noLim3) || end[next - 1] > end[next - 2])) ++next;
    double start = limit * (1.0lf - band);
    if (band > 0.0lf && d > start) {
        c.farLevel = next;
        c.weightFar = float((d - start) / (limit - start));
    }
    if (c.weightFar == 0.0) c.farLevel = c.nearLevel;
    return c;
}

// render::orderBucket of the tree-space view direction.
uint orderBucket(vec3 dir) {
    uint best = 0u;
    float bestDot = -2.0;
    for (int i = 0; i < 26; ++i) {
        float d = dot(uBucketDirections[i], dir);
        if (d > bestDot) {
            bestDot = d;
            best = uint(i);
        }
    }
    return best;
}

// The inverse of treeDirToWorld (render/lod_pass.cpp worldDirToTree).
vec3 worldDirToTreeOf(TreeInstanceGpu t, vec3 d) {
    float c = cos(t.tintRotation.a), s = sin(t.tintRotation.a);
    return vec3(c * d.x - s * d.z, d.y, s * d.x + c * d.z);
}

uint programOf(int level, bool resolved) {
    if (level == 4) return uWholeTrees != 0 ? uint(LOD_PROGRAM_VOLUME) : uint(LOD_PROGRAM_TWIGS);
    if (level == 3) return uint(LOD_PROGRAM_TWIGS);
    if (level == 2) return resolved ? uint(LOD_PROGRAM_RESOLVED) : uint(LOD_PROGRAM_SPRITES);
    return uint(LOD_PROGRAM_NEEDLES);
}

void main() {
    uint i = gl_GlobalInvocationID.x;
    if (i >= uint(uInstanceCount)) return;
    TreeInstanceGpu t = trees[i];
    uint proto = treePrototypes[i];
    LodPrototypeGpu p = prototypes[proto];
    vec3 centre = treeSpheres[i].xyz;
    float radius = treeSpheres[i].w;
    float distance = length(centre - frame.eyeWorld.xyz);
    float pixelAngle = frame.viewport.z;
    // Grown by the proxies' reach past the geometry (render::proxyPaddingWorld).
    float reach = radius + uProxyReachPixels * pixelAngle * (distance + radius);
    bool inside = true;
    for (int k = 0; k < 6; ++k) {
        float s = dot(uFrustum[k].xyz, centre) + uFrustum[k].w;
        if (s < -reach) {
            atomicAdd(counters[LOD_STATS + LOD_STAT_CULLED], 1u);
            return;
        }
        if (s < reach) inside = false;
    }
    uint stats = LOD_STATS;
    if (!inside) atomicAdd(counters[stats + LOD_STAT_CROSSING], 1u);

    // The level(s): forced, or by distance with the limits scaled with the tree.
    LodChoice c = LodChoice(uForcedLevel, uForcedLevel, 0.0);
    if (uForcedLevel == 0) {
        double scale = double(t.positionScale.w);
        dvec3 lim = p.limits.xyz;
        if (p.limitsGiven.x == 0u) lim.x *= scale;
        if (p.limitsGiven.y == 0u) lim.y = max(lim.y * scale, lim.x);
        if (p.limitsGiven.z == 0u) lim.z = max(lim.z * scale, lim.x); // render::treeLodLimits
        lim *= p.limits.w; // the frame budget's factor (1: full quality)
        c = chooseLevel(double(distance), lim, uFadeBand);
    }
    atomicAdd(counters[stats + LOD_STAT_LEVEL0 + uint(c.nearLevel)], 1u);

    // Order bucket: the view direction in tree space (LodPass::draw's bucketOf).
    vec3 view = centre - frame.eyeWorld.xyz;
    float len = length(view);
    uint bucket = orderBucket(worldDirToTreeOf(t, len > 0.0 ? view / len : vec3(0.0, 0.0, -1.0)));
    // Level 2 resolved where its nearest cones are kResolvedConePixels or more across.
    float coneWorld = 2.0 * t.positionScale.w * p.cone.x;
    float nearest = max(distance - radius, coneWorld);
    bool resolved = coneWorld / (pixelAngle * nearest) >= uResolvedConePixels;

    uint flags = bucket | (inside ? 0u : LOD_FLAG_CROSSING);
    // Splatted: the same test as the proxy fit's, on the same inputs (lod/tree_proxy.comp).
    bool splat = uSplat != 0 && treeSplatted(treeSphereRadiusPx(t, p.sphere, pixelAngle));
    // Keyed as if 2^64 times farther: first in its group, back to front, and still distinct
    // (an exact scaling; one key for them all crowds the radix sort's bins).
    float splatDistance = distance * 18446744073709551616.0;
    if (c.weightFar > 0.0 && c.farLevel != c.nearLevel) {
        atomicAdd(counters[stats + LOD_STAT_FADING], 1u);
        // The far level with the wood; level 4's volume has its own wood, so a nearer level
        // fading into it draws its wood at its own weight (FrameRenderer::drawTreesLod).
        bool nearWood = c.farLevel == 4;
        uint pFar = programOf(c.farLevel, resolved), pNear = programOf(c.nearLevel, resolved);
        uint gFar = lodGroup(pFar, proto), gNear = lodGroup(pNear, proto);
        bool splatFar = splat && pFar == uint(LOD_PROGRAM_VOLUME);
        drawInfo[2u * i] = uvec4(i, floatBitsToUint(c.weightFar), floatBitsToUint(1.0),
                                 flags | LOD_FLAG_WOOD | (splatFar ? LOD_FLAG_SPLAT : 0u));
        if (splatFar) atomicAdd(counters[stats + LOD_STAT_SPLATS], 1u);
        float wNear = 1.0 - c.weightFar;
        drawInfo[2u * i + 1u] = uvec4(i, floatBitsToUint(wNear), floatBitsToUint(nearWood ? wNear : 1.0),
                                      flags | (nearWood ? LOD_FLAG_WOOD : 0u));
        atomicAdd(counters[stats + LOD_STAT_DRAWS], 2u);
        drawKeys[2u * i] = lodDrawKey(gFar, splatFar ? splatDistance : distance, 2u * i);
        drawKeys[2u * i + 1u] = lodDrawKey(gNear, distance, 2u * i + 1u);
        atomicAdd(counters[gFar], 1u);
        atomicAdd(counters[gNear], 1u);
        atomicAdd(counters[LOD_PROGRAM_COUNTS + pFar * uint(uPrototypeCount) + proto], 1u);
        atomicAdd(counters[LOD_PROGRAM_COUNTS + pNear * uint(uPrototypeCount) + proto], 1u);
        if (c.farLevel != 4 || uWholeTrees == 0) atomicAdd(counters[LOD_WOOD_COUNTS + proto], 1u);
        if (nearWood) atomicAdd(counters[LOD_WOOD_COUNTS + proto], 1u);
    } else {
        uint program = programOf(c.nearLevel, resolved), g = lodGroup(program, proto);
        bool splatOne = splat && program == uint(LOD_PROGRAM_VOLUME);
        drawInfo[2u * i] = uvec4(i, floatBitsToUint(1.0), floatBitsToUint(1.0),
                                 flags | LOD_FLAG_WOOD | (splatOne ? LOD_FLAG_SPLAT : 0u));
        if (splatOne) atomicAdd(counters[stats + LOD_STAT_SPLATS], 1u);
        atomicAdd(counters[stats + LOD_STAT_DRAWS], 1u);
        drawKeys[2u * i] = lodDrawKey(g, splatOne ? splatDistance : distance, 2u * i);
        atomicAdd(counters[g], 1u);
        atomicAdd(counters[LOD_PROGRAM_COUNTS + program * uint(uPrototypeCount) + proto], 1u);
        if (c.nearLevel != 4 || uWholeTrees == 0) atomicAdd(counters[LOD_WOOD_COUNTS + proto], 1u);
    }
}
