// Level 4, the whole tree (seed §4.1.3, I_arbre: the branch shader integrated over the
// branches, its Figure 8): the crown as one semi-opaque volume per prototype, built once at
// start-up from level 3 (render/lod_tree.hpp, glsl/lod/tree_*.comp) and ray marched here.
//
// What it integrates, exactly (up to the tables' resolution):
//  * Extinction. Level 3 draws each twig as a layer of coverage C_i(V) (its true union:
//    n cones' unions times the twig overlap, glsl/lod/twig_light.glsl lodTwigUnionGain) and each
//    thin wood segment as a layer of its projected area (seed Eq 5 with caps). Level 4 spreads
//    each element's direction-mean coverage C̄_i along its axis into a density grid ρ(x)
//    (area per volume, trilinear splats) and gives the direction dependence by one factor per
//    prototype, G(V) = Σ C_i(V) / Σ C̄_i: σ(x, V) = ρ_twig(x) G_twig(V) + ρ_wood(x) G_wood(V).
//    So ∫ σ dV = Σ C_i(V): the volume's total cross-section in every direction is level 3's
//    summed coverage, exactly.
//  * Light per covered area: level 3's width-averaged twig shader (twigShadeWidthAveragedNodes,
//    lib/twig.glsl: its light over its opacity) and the needle shader on the wood (Eq 1, 3),
//    averaged over the prototype's twigs weighted by their coverage C_i(V), for every (V, L),
//    plus the sky term (lodConeSkyFactor, lodNeedleSkyFactor) weighted alike.
//  * Compositing: Beer–Lambert along the eye ray, exact exponential per step, which is what
//    level 3's independent layers tend to when each twig covers a small part of a pixel
//    (1 − Π(1 − c_i) → 1 − exp(−Σ c_i)).
// What it approximates:
//  * The orientation of the twigs is the prototype's mean everywhere in the crown (one G(V),
//    one light table), not cell by cell.
//  * The light table is symmetrised about the trunk (+Y): the twigs are averaged over turns
//    about it, so it depends on (V.y, L.y, the azimuth between them) only, as the cone table
//    of level 2 does about the cone axis; the instance's own rotation then drops out.
//  * Within a grid cell the density is smooth (no twig-scale structure, no hot spot): level 4
//    is used where a cell is below a pixel (lim3, render/lod.hpp).
//  * No self-shadowing, as levels 0-3 (lib/phong.glsl, lib/cone.glsl, TWIG_SELF_SHADOWING 0).
// Shadows from the sun's view (issue #15) can use treeVolumeTransmittance() along L.
#ifndef CONIFER_TREE_GLSL
#define CONIFER_TREE_GLSL

#ifndef TREE_MAX_STEPS
#define TREE_MAX_STEPS 96
#endif
// The march's step, in grid cells: the midpoint rule on the trilinear density, exact
// exponentials per step (so the step only sets how well the optical depth is integrated). A
// cell, not half of one: level 4 vs 3 on the test trees moved by at most 0.8 points (test_lod_tree)
// and a level-4 frame of the 204-tree scene took 217-230 ms instead of 255-353 ms (viewer p50,
// 960x540, interleaved runs, llvmpipe loaded; docs/lod.md).
#ifndef TREE_STEP_CELLS
#define TREE_STEP_CELLS 1.0
#endif

// The volume of one prototype in tree space (metres, Y up, the trunk's foot at the origin):
// the density grid spans [gridMin, gridMax] (texel centres at cell centres, one empty cell
// of padding on every side), sampled trilinearly; `cell` is its cell size.
struct TreeVolume {
    vec3 gridMin;
    vec3 gridMax;
    float cell;
};

// The ray's entry and exit distances through the box [lo, hi] (slab test); t1 < t0: missed.
vec2 treeBoxInterval(vec3 lo, vec3 hi, vec3 origin, vec3 dir) {
    // A component exactly 0 (a table direction on the horizon) taken as 1e-12: with
    // sign(dir + 1e-30) the interval came out empty there on llvmpipe (the horizon cells'
    // marched coverage 0, their clumping index at its clamp).
    vec3 inv = 1.0 / mix(dir, vec3(1e-12), lessThan(abs(dir), vec3(1e-12)));
    vec3 a = (lo - origin) * inv, b = (hi - origin) * inv;
    vec3 tNear = min(a, b), tFar = max(a, b);
    float t0 = max(max(tNear.x, tNear.y), max(tNear.z, 0.0));
    float t1 = min(min(tFar.x, tFar.y), tFar.z);
    return vec2(t0, t1);
}

// (ρ_twig, ρ_wood) at tree-space point p: area per volume, tree units.
vec2 treeDensity(sampler3D density, TreeVolume v, vec3 p) {
    return texture(density, (p - v.gridMin) / (v.gridMax - v.gridMin)).rg;
}

// The eye ray's march: the transmittance through the whole crown, and the shares of the
// covered fraction (1 − T) that come from twigs and from wood (x + y = 1 − T):
// Σ_k T_k (1 − e^(−Δτ_k)) Δτ_twig,k / Δτ_k, and the same for wood. `gain` = (G_twig(V),
// G_wood(V)), the direction factors of the extinction. Steps of TREE_STEP_CELLS cells at most.
struct TreeMarch {
    float transmittance;
    float twig; // share of the covered fraction from twigs
    float wood; // from wood
};

// One step's optical depths (twig, wood) Δτ absorbed into m, exact exponential; returns the
// (twig, wood) shares of the pixel it absorbed (lod/tree_volume_sky.glsl weighs them by S).
vec2 treeMarchAbsorb(inout TreeMarch m, vec2 dTau) {
    float dt = dTau.x + dTau.y;
    if (dt <= 0.0) return vec2(0.0);
    float absorbed = m.transmittance * (1.0 - exp(-dt));
    vec2 share = absorbed * dTau / dt;
    m.twig += share.x;
    m.wood += share.y;
    m.transmittance *= exp(-dt);
    return share;
}

// The steps over the stretch `span` for steps of at most `stepLength`: at least one, at most
// TREE_MAX_STEPS, evenly spaced (every march of the volume, here, in lod/ and the tables).
int treeMarchSteps(vec2 span, float stepLength) {
    return clamp(int(ceil((span.y - span.x) / stepLength)), 1, TREE_MAX_STEPS);
}

// The march over the stretch [span.x, span.y] of the ray, stopping once the transmittance is
// below `stopTransmittance` (0: never): what is left behind it can change the pixel by at most
// that fraction of its light. The start-up tables (tree_opacity.comp) march the whole box to
// the end, since they scale the optical depth afterwards.
TreeMarch treeVolumeMarchFootprint(sampler3D density, sampler3D mips, int level, TreeVolume v, vec3 origin, vec3 dir,
                                   vec2 gain, vec2 span, float stopTransmittance);
TreeMarch treeVolumeMarchSpan(sampler3D density, TreeVolume v, vec3 origin, vec3 dir, vec2 gain, vec2 span,
                              float stopTransmittance) {
    return treeVolumeMarchFootprint(density, density, 0, v, origin, dir, gain, span, stopTransmittance);
}

// The march matched to the pixel footprint (docs/lod.md "The march matched to the pixel
// footprint"): one eye ray per pixel stands for the pixel's whole footprint across the ray, so
// where that footprint spans several cells, structure finer than it is not resolved by the
// ray, only sampled. There the ray marches the density pre-filtered to half the footprint
// instead, mip `level` of the atlas (render::treeDensityHalved `level` times: each coarse cell
// keeps the mean transmittance of the columns of cells through it), with steps of 2^level cells: the level-0 march of a grid 2^level times coarser (cone tracing, one
// level per ray). Level 0 is treeVolumeMarchSpan itself, bit for bit. The mips spread the
// density up to 1.5 · 2^level cells beyond the grid's box (the atlas keeps that much empty
// around each grid, render::kTreeDensityMipGap), so a coarse ray marches the occupied stretch
// widened by that much, within the box widened alike (treeFootprintBox; lod/tree_volume.frag).
#define TREE_DENSITY_MIPS 4
// The level for a footprint of `footprintCells` cells: 2^(l+1) the largest power of two not
// above it. Half the footprint: the whole one moved §5.2's lone trees' tree signal by −4.9 %,
// half by −1.0 % (tests/lod/test_footprint_march, at 320x180).
int treeFootprintLevel(float footprintCells) {
    return clamp(int(floor(log2(max(footprintCells, 1.0)))) - 1, 0, TREE_DENSITY_MIPS - 1);
}
vec2 treeDensityLevel(sampler3D mips, TreeVolume v, vec3 p, int level) {
    return textureLod(mips, (p - v.gridMin) / (v.gridMax - v.gridMin), float(level)).rg;
}
// The density of mip `level` at p: level 0 the full density (treeDensity, bit for bit).
vec2 treeDensityAt(sampler3D density, sampler3D mips, TreeVolume v, vec3 p, int level) {
    if (level == 0) return treeDensity(density, v, p);
    return treeDensityLevel(mips, v, p, level);
}
// How far mip `level`'s density reaches beyond the grid's box (tree units), and the box
// widened by it.
float treeFootprintReach(TreeVolume v, int level) { return 1.5 * float(1 << level) * v.cell; }
TreeVolume treeFootprintBox(TreeVolume v, int level) {
    float widen = treeFootprintReach(v, level);
    return TreeVolume(v.gridMin - widen, v.gridMax + widen, v.cell);
}
// The march's step at mip `level`: 2^level cells of TREE_STEP_CELLS (tree units).
float treeMarchStepLength(TreeVolume v, int level) { return TREE_STEP_CELLS * float(1 << level) * v.cell; }
TreeMarch treeVolumeMarchFootprint(sampler3D density, sampler3D mips, int level, TreeVolume v, vec3 origin, vec3 dir,
                                   vec2 gain, vec2 span, float stopTransmittance) {
    TreeMarch m = TreeMarch(1.0, 0.0, 0.0);
    vec2 t = span;
    if (!(t.y > t.x)) return m;
    int steps = treeMarchSteps(t, treeMarchStepLength(v, level));
    float ds = (t.y - t.x) / float(steps);
    for (int k = 0; k < steps; ++k) {
        vec2 rho = treeDensityAt(density, mips, v, origin + (t.x + (float(k) + 0.5) * ds) * dir, level);
        treeMarchAbsorb(m, rho * gain * ds);
        if (m.transmittance < stopTransmittance) break;
    }
    return m;
}

TreeMarch treeVolumeMarchUntil(sampler3D density, TreeVolume v, vec3 origin, vec3 dir, vec2 gain,
                               float stopTransmittance) {
    return treeVolumeMarchSpan(density, v, origin, dir, gain, treeBoxInterval(v.gridMin, v.gridMax, origin, dir),
                               stopTransmittance);
}

// The stretch of the ray, within `span`, from the first to the last block of the occupancy
// grid it crosses that holds density (render/lod_tree.cpp: a block is `block` cells on a side,
// marked where any cell it reads from, its own or one beyond, is non-zero), by a 3D DDA over the
// blocks (Amanatides & Woo 1987). The density is exactly zero outside the occupied blocks, so
// marching only this stretch changes nothing but where the steps fall; the rays through a
// conifer's grid box mostly cross empty corners and the air around a bare bole.
// treeOccupiedSpanIn: the grid's blocks at `base` of a texture holding several (`blocks` of them).
vec2 treeOccupiedSpanIn(sampler3D occupancy, ivec3 base, ivec3 blocks, TreeVolume v, int block, vec3 origin, vec3 dir,
                        vec2 span) {
    if (!(span.y > span.x)) return span;
    float blockWorld = v.cell * float(block);
    vec3 p = (origin + span.x * dir - v.gridMin) / blockWorld;
    ivec3 cell = clamp(ivec3(floor(p)), ivec3(0), blocks - 1);
    vec3 stepDir = sign(dir);
    vec3 invDir = 1.0 / max(abs(dir), vec3(1e-12));
    // The ray parameter at which it leaves the current block along each axis.
    vec3 nextBoundary = (vec3(cell) + max(stepDir, vec3(0.0))) * blockWorld + v.gridMin;
    vec3 tMax = span.x + abs(nextBoundary - (origin + span.x * dir)) * invDir;
    tMax = mix(tMax, vec3(1e30), equal(dir, vec3(0.0)));
    vec3 tDelta = blockWorld * invDir;
    float tEnter = span.x, first = 1e30, last = -1e30;
    for (int k = 0; k < 256; ++k) {
        float tLeave = min(min(tMax.x, tMax.y), min(tMax.z, span.y));
        if (texelFetch(occupancy, base + cell, 0).r > 0.0) { // R8 UNORM: 1/255 where occupied
            first = min(first, tEnter);
            last = tLeave;
        }
        if (tLeave >= span.y) break;
        tEnter = tLeave;
        if (tMax.x <= tMax.y && tMax.x <= tMax.z) {
            cell.x += int(stepDir.x);
            tMax.x += tDelta.x;
        } else if (tMax.y <= tMax.z) {
            cell.y += int(stepDir.y);
            tMax.y += tDelta.y;
        } else {
            cell.z += int(stepDir.z);
            tMax.z += tDelta.z;
        }
        if (any(lessThan(cell, ivec3(0))) || any(greaterThanEqual(cell, blocks))) break;
    }
    return vec2(max(first, span.x), min(last, span.y));
}
vec2 treeOccupiedSpan(sampler3D occupancy, TreeVolume v, int block, vec3 origin, vec3 dir, vec2 span) {
    return treeOccupiedSpanIn(occupancy, ivec3(0), textureSize(occupancy, 0), v, block, origin, dir, span);
}

TreeMarch treeVolumeMarch(sampler3D density, TreeVolume v, vec3 origin, vec3 dir, vec2 gain) {
    return treeVolumeMarchUntil(density, v, origin, dir, gain, 0.0);
}

// Optical depth along a ray through the crown (any direction: the eye's, or towards a sun
// for shadows); `gain` as above for that direction.
float treeVolumeDepth(sampler3D density, TreeVolume v, vec3 origin, vec3 dir, vec2 gain) {
    vec2 t = treeBoxInterval(v.gridMin, v.gridMax, origin, dir);
    if (!(t.y > t.x)) return 0.0;
    int steps = treeMarchSteps(t, TREE_STEP_CELLS * v.cell);
    float ds = (t.y - t.x) / float(steps);
    float tau = 0.0;
    for (int k = 0; k < steps; ++k)
        tau += dot(treeDensity(density, v, origin + (t.x + (float(k) + 0.5) * ds) * dir), gain) * ds;
    return tau;
}

// Transmittance of a tree proxy along a direction (for shadows from the sun's view).
float treeVolumeTransmittance(sampler3D density, TreeVolume v, vec3 origin, vec3 dir, vec2 gain) {
    return exp(-treeVolumeDepth(density, v, origin, dir, gain));
}

// The prototype's direction tables (render/lod_tree.hpp): TREE_DIR_AZIMUTH x TREE_DIR_COS
// cells of equal solid angle, texel (ia, ic) for the direction of azimuth 2π (ia + ½)/na
// (from +X towards +Z) and cos θ = −1 + 2 (ic + ½)/nc to +Y. Linear, repeating in azimuth.
vec2 treeDirectionCoord(vec3 dirTree) {
    float az = atan(dirTree.z, dirTree.x);
    return vec2(az * (0.5 / 3.14159265358979) + (az < 0.0 ? 1.0 : 0.0), 0.5 * (clamp(dirTree.y, -1.0, 1.0) + 1.0));
}

// The light table (render/lod_tree.hpp): nodes at cos θ_V, cos θ_L in [−1, 1] and the
// azimuth between V and L about +Y in [0, π]; texel centres at the nodes.
vec3 treeLightCoord(vec3 V, vec3 L, ivec3 size) {
    vec2 vp = V.xz, lp = L.xz;
    float lv = length(vp), ll = length(lp);
    float dAz = (lv > 1e-6 && ll > 1e-6) ? acos(clamp(dot(vp, lp) / (lv * ll), -1.0, 1.0)) : 0.0;
    vec3 x = vec3(0.5 * (clamp(V.y, -1.0, 1.0) + 1.0), 0.5 * (clamp(L.y, -1.0, 1.0) + 1.0), dAz / 3.14159265358979);
    return (x * vec3(size - 1) + 0.5) / vec3(size);
}

#endif
