// Level 4's proxy, fitted once per tree (lod/tree_proxy.comp, before the draws of either path)
// and read by its four vertices (lod/tree_volume.vert): on llvmpipe the vertex stage runs on
// the submitting thread, four times per tree and masked through every branch, while a compute
// dispatch runs once per tree on the driver's threads. Needs lod/tree_volume.glsl (the records,
// the opacity table) and lod/lod_items.glsl (the draw records).
#ifndef CONIFER_LOD_TREE_PROXY_GLSL
#define CONIFER_LOD_TREE_PROXY_GLSL

// One per draw record slot (render::TreeVolumePass, 48 bytes): the quad's corners in pixels,
// (0, 1 bottom left and right, 2, 3 top), its clip depth and w, the integrated coverage spread
// over each of its pixels, and the march's weight (vResolved; below 0: not drawn, the eye
// inside the tree's sphere).
struct TreeProxyGpu {
    vec4 corners01;
    vec4 corners23;
    vec4 depth; // x clip z, y clip w, z spread (not clipped at 1), w resolved
};
layout(std430, binding = 25) buffer TreeProxies { TreeProxyGpu treeProxies[]; };

vec2 clipToPx(vec4 clip, vec2 viewport) { return (clip.xy / clip.w * 0.5 + 0.5) * viewport; }

// The crown's hull (the record's crownRings) projected, in pixels: its points in the frame of the trunk's
// projected axis (origin at the axis' lowest point, y along the axis, x across; seen along the
// axis, the screen's axes) and its screen rectangle. False where a point is behind the eye.
const int kHullPoints = TREE_CROWN_RINGS * TREE_CROWN_RING_POINTS;
struct CrownHullPx {
    vec2 origin, axis, across;
    vec2 q[kHullPoints];
    vec2 ringLow[TREE_CROWN_RINGS], ringHigh[TREE_CROWN_RINGS]; // each ring's screen rectangle
    vec2 low, high;
};
bool projectCrownHull(TreeInstanceGpu t, TreeVolumeRecord rec, vec2 viewport, out CrownHullPx h) {
    vec4 c0 = frame.viewProjection * vec4(treeToWorld(t, vec3(0.0, crownRing(rec, 0).x, 0.0)), 1.0);
    vec4 c1 = frame.viewProjection * vec4(treeToWorld(t, vec3(0.0, crownRing(rec, TREE_CROWN_RINGS - 1).x, 0.0)), 1.0);
    if (c0.w <= 0.0 || c1.w <= 0.0) return false;
    h.origin = clipToPx(c0, viewport);
    vec2 a = clipToPx(c1, viewport) - h.origin;
    h.axis = length(a) > 2.0 ? normalize(a) : vec2(0.0, 1.0);
    h.across = vec2(h.axis.y, -h.axis.x);
    h.low = vec2(1e30);
    h.high = vec2(-1e30);
    for (int r = 0; r < TREE_CROWN_RINGS; ++r) {
        h.ringLow[r] = vec2(1e30);
        h.ringHigh[r] = vec2(-1e30);
        for (int k = 0; k < TREE_CROWN_RING_POINTS; ++k) {
            float phi = 6.28318530718 * float(k) / float(TREE_CROWN_RING_POINTS);
            vec2 ring = crownRing(rec, r);
            vec3 p = vec3(ring.y * cos(phi), ring.x, ring.y * sin(phi));
            vec4 clip = frame.viewProjection * vec4(treeToWorld(t, p), 1.0);
            if (clip.w <= 0.0) return false;
            vec2 px = clipToPx(clip, viewport);
            h.low = min(h.low, px);
            h.high = max(h.high, px);
            h.ringLow[r] = min(h.ringLow[r], px);
            h.ringHigh[r] = max(h.ringHigh[r], px);
            vec2 d = px - h.origin;
            h.q[r * TREE_CROWN_RING_POINTS + k] = vec2(dot(d, h.across), dot(d, h.axis));
        }
    }
    return true;
}

// The corners (0, 1 bottom left and right, 2, 3 top) of a quad that holds the projected
// hull with a tenth of a pixel to spare (float rounding); false where it is not smaller than rectArea. Each side is
// the line x = ±(c + s (y − y0)) of least area over a few slopes s (a conifer narrows upwards:
// s < 0), c the least that keeps every hull point inside.
bool crownQuad(CrownHullPx h, float rectArea, inout vec2 cornersPx[4]) {
    const float slopes[9] = float[9](-0.8, -0.6, -0.45, -0.3, -0.2, -0.1, 0.0, 0.2, 0.5);
    float y0 = 1e30, y1 = -1e30;
    for (int i = 0; i < kHullPoints; ++i) {
        y0 = min(y0, h.q[i].y);
        y1 = max(y1, h.q[i].y);
    }
    float len = y1 - y0;
    // Each side alone: the area between it and the axis is c len + s len² / 2.
    vec2 best = vec2(1e30), c = vec2(0.0), s = vec2(0.0); // (left, right)
    for (int j = 0; j < 9; ++j) {
        vec2 cj = vec2(-1e30);
        for (int i = 0; i < kHullPoints; ++i) {
            float dy = slopes[j] * (h.q[i].y - y0);
            cj = max(cj, vec2(-h.q[i].x - dy, h.q[i].x - dy));
        }
        vec2 area = cj * len + 0.5 * slopes[j] * len * len;
        if (area.x < best.x) { best.x = area.x; c.x = cj.x; s.x = slopes[j]; }
        if (area.y < best.y) { best.y = area.y; c.y = cj.y; s.y = slopes[j]; }
    }
    // A tenth of a pixel outwards on every side (the margin on c, measured across the slanted side,
    // keeps both ends' widths positive).
    const float margin = 0.1;
    c += margin * sqrt(1.0 + s * s);
    float yb = y0 - margin, yt = y1 + margin;
    float wb = c.x + c.y + (s.x + s.y) * (yb - y0), wt = c.x + c.y + (s.x + s.y) * (yt - y0);
    if (0.5 * (wb + wt) * (yt - yb) >= rectArea) return false;
    for (int corner = 0; corner < 4; ++corner) {
        float y = corner >= 2 ? yt : yb;
        float x = (corner & 1) == 1 ? c.y + s.y * (y - y0) : -(c.x + s.x * (y - y0));
        cornersPx[corner] = h.origin + h.across * x + h.axis * y;
    }
    return true;
}

// A blended tree's proxy (its integrated coverage spread evenly over the pixels it covers,
// which must then be counted exactly): a trapezoid around the projected hull, its bottom and
// top on the pixel rows rowsPx (lowPx.y, highPx.y, integers), its two slanted sides each between
// an odd and an even sixteenth of a pixel. Then no pixel centre (i + 1/2, j + 1/2) lies on a
// side: with h = top - bottom rows and m the row, the left side meets the centre's row at
// xb + (xt - xb) (2m + 1) / (2h), in sixteenths, and equality with 16 i + 8 would make
// (16 i + 8 - xb) 2h (even) equal (xt - xb) (2m + 1) (odd). So every rasteriser with at least
// 4 sub-pixel bits (GL's minimum) covers exactly the centres strictly inside, which are
// counted here exactly. x16: (bottom left, bottom right, top left, top right) in 1/16 px;
// false where it cannot be made (then the rectangle stays).
bool crownTrapezoid(CrownHullPx h, vec2 rowsPx, out ivec4 x16, out int pixels) {
    const float slopes[7] = float[7](-0.4, -0.2, -0.1, 0.0, 0.1, 0.2, 0.4);
    float yb = rowsPx.x, height = rowsPx.y - rowsPx.x;
    // Each side x = c + s (y - yb): its slope the one of least area between it and the axis
    // (c H + s H² / 2) holding each ring's screen rectangle (x - s (y - yb) is least and largest
    // over a rectangle at its corners: 6 rectangles a slope, not 48 points), then c the least
    // that holds every point of the hull.
    vec2 best = vec2(1e30), c = vec2(0.0), s = vec2(0.0); // (left, right)
    for (int j = 0; j < 7; ++j) {
        vec2 cj = vec2(1e30, -1e30);
        for (int r = 0; r < TREE_CROWN_RINGS; ++r) {
            vec2 sy = slopes[j] * (vec2(h.ringLow[r].y, h.ringHigh[r].y) - yb);
            cj = vec2(min(cj.x, h.ringLow[r].x - max(sy.x, sy.y)), max(cj.y, h.ringHigh[r].x - min(sy.x, sy.y)));
        }
        vec2 mid = cj + 0.5 * slopes[j] * height; // each side's mean x
        if (-mid.x < best.x) { best.x = -mid.x; c.x = cj.x; s.x = slopes[j]; }
        if (mid.y < best.y) { best.y = mid.y; c.y = cj.y; s.y = slopes[j]; }
    }
    c = vec2(1e30, -1e30);
    for (int i = 0; i < kHullPoints; ++i) {
        vec2 px = h.origin + h.across * h.q[i].x + h.axis * h.q[i].y;
        vec2 x = px.x - s * (px.y - yb);
        c = vec2(min(c.x, x.x), max(c.y, x.y));
    }
    // Outwards onto the grid of sixteenths, with a margin for the float rounding of the projection.
    const float margin = 0.05;
    x16 = ivec4(floor(16.0 * (c.x - margin)), ceil(16.0 * (c.y + margin)),
                floor(16.0 * (c.x + s.x * height - margin)), ceil(16.0 * (c.y + s.y * height + margin)));
    if (((x16.x ^ x16.z) & 1) == 0) x16.z -= 1; // odd against even: still outwards
    if (((x16.y ^ x16.w) & 1) == 0) x16.w += 1;
    int rows = int(height);
    if (rows <= 0 || rows > 64 || x16.y <= x16.x || x16.w <= x16.z || max(x16.y, x16.w) - min(x16.x, x16.z) > 16 * 64)
        return false;
    // The centres strictly inside, row by row: the centre 16 k + 8 lies right of the left side
    // where k > (x_left(row) - 8) / 16 = n / (16 h), n an integer (below 2^24 here, exact in
    // float, as 16 h is), and never an integer multiple of it (no centre on a side); its distance
    // to one, >= 1 / (16 h) >= 1 / 16384, is far above the float quotient's rounding (4e-6 at the
    // 70 px it can reach), so the floors below are the exact ones. Relative to a base that keeps
    // every term positive.
    int base = ((min(x16.x, x16.z) >> 4) - 1) << 4;
    vec4 r = vec4(x16 - base);
    float h16 = float(16 * rows), unit = 16.0 * h16;
    pixels = 0;
    for (int m = 0; m < rows; ++m) {
        float dy = float(16 * m + 8);
        float nl = r.x * h16 + (r.z - r.x) * dy - 8.0 * h16;
        float nr = r.y * h16 + (r.w - r.y) * dy - 8.0 * h16;
        // The first centre right of the left side, the last one left of the right side.
        pixels += max(0, int(ceil(nr / unit)) - int(floor(nl / unit)) - 1);
    }
    return pixels > 0;
}


// The proxy of the tree of draw record `d`. The proxy, of whole pixels. Where the fragments
// march: the screen rectangle of the prototype's density grid box (8 corners projected), at
// the depth of its nearest corner. For a conifer (tall, narrow) that is 3-10x fewer pixels than
// a square over the bounding sphere, and every pixel whose ray meets the box is inside it (the
// box projects inside the rectangle of its corners). Where the tree is drawn with its
// integrated coverage only: a square of TREE_TINY_FILL of its diameter (at least one pixel), so
// a tree below a pixel is one pixel, not a blob.
TreeProxyGpu treeVolumeProxy(LodDrawRecord d) {
    TreeProxyGpu proxy;
    TreeInstanceGpu t = trees[d.instance];
    TreeVolumeRecord r = treeVolumeRecords[treeVolumePrototypes[d.instance]];
    vec3 gridMin = r.gridMin.xyz, gridMax = r.gridMax.xyz;
    float scale = t.positionScale.w;
    vec3 centre = treeToWorld(t, r.sphere.xyz);
    float radius = scale * r.sphere.w;
    vec3 toEye = frame.eyeWorld.xyz - centre;
    float dist = length(toEye);
    vec3 V = toEye / max(dist, 1e-30);
    vec4 clipCentre = frame.viewProjection * vec4(centre, 1.0);
    vec4 clipFront = frame.viewProjection * vec4(centre + V * min(radius, 0.999 * dist), 1.0);
    if (dist <= radius || clipCentre.w <= 0.0 || clipFront.w <= 0.0) {
        proxy.depth = vec4(0.0, 1.0, 0.0, -1.0); // the eye inside the sphere: not drawn
        return proxy;
    }
    vec2 viewport = frame.viewport.xy;
    float pixelWorld = frame.viewport.z * dist;
    // The cull's function (lod/tree_splat.glsl): the trees it splats are those of one pixel here.
    float radiusPx = treeSphereRadiusPx(t, r.sphere, frame.viewport.z);
    float resolved = smoothstep(TREE_RESOLVED_PX0, TREE_RESOLVED_PX1, 2.0 * radiusPx);
    vec2 lowPx, highPx;
    vec4 clipNear = clipFront;
    bool boxInFront = true, hullInFront = false;
    CrownHullPx hull;
    if (resolved > 0.0) {
        lowPx = vec2(1e30);
        highPx = vec2(-1e30);
        for (int k = 0; k < 8; ++k) {
            vec3 c = mix(gridMin, gridMax, vec3(k & 1, (k >> 1) & 1, (k >> 2) & 1));
            vec4 clip = frame.viewProjection * vec4(treeToWorld(t, c), 1.0);
            if (clip.w <= 1e-6 * dist) {
                boxInFront = false;
                break;
            }
            vec2 px = (clip.xy / clip.w * 0.5 + 0.5) * viewport;
            lowPx = min(lowPx, px);
            highPx = max(highPx, px);
            if (clip.w < clipNear.w) clipNear = clip;
        }
        // Both the box's and the crown hull's rectangles hold the crown: their overlap.
        hullInFront = TREE_HULL_QUAD != 0 && boxInFront && projectCrownHull(t, r, viewport, hull);
        if (hullInFront) {
            lowPx = max(lowPx, hull.low);
            highPx = min(highPx, hull.high);
        }
        lowPx = floor(lowPx);
        highPx = ceil(highPx);
        // A corner nearer than the near plane (reversed Z: depth above 1) would clip the
        // whole proxy away: keep the sphere's front there.
        if (clipNear.z > clipNear.w) clipNear = clipFront;
    }
    if (resolved <= 0.0 || !boxInFront) {
        // The tiny square, or a box reaching behind the eye (a forced level 4 close up): the
        // square over the sphere, as the box has no rectangle then.
        float n = resolved > 0.0 ? ceil(2.0 * radiusPx) + 2.0 : treeTinySquarePx(radiusPx);
        vec2 centrePx = (clipCentre.xy / clipCentre.w * 0.5 + 0.5) * viewport;
        lowPx = floor(centrePx - 0.5 * n + 0.5);
        highPx = lowPx + n;
        clipNear = clipFront;
    }
    vec2 cornersPx[4] = vec2[4](lowPx, vec2(highPx.x, lowPx.y), vec2(lowPx.x, highPx.y), highPx);
    // A marched tree's pixels are those whose centre's ray meets density, all inside the
    // crown hull's projection: a quad around it, where smaller than the rectangle, spares the
    // fragments of the box's corners (a conifer's cone in its box: about half of them).
    if (resolved >= 1.0 && hullInFront) crownQuad(hull, (highPx.x - lowPx.x) * (highPx.y - lowPx.y), cornersPx);

    // The integrated coverage spread evenly over the proxy's pixels. The tree's coverage A
    // (world area across V) subtends A / d² of solid angle, and a pixel at the angle θ off the
    // view axis subtends p² cos³θ (p the pixel angle): each of the proxy's n pixels gets
    // A / (n p² d² cos³θ). (Without the cos³θ the trees off the axis lost up to half their
    // coverage: -19 % over a 45° view of a stand of 3-px trees; lib/frame.glsl).
    vec3 Vt = worldDirToTree(t, V);
    float opacity = texture(uOpacity, vec3(treeDirectionCoord(Vt), float(r.blocks.w))).r;
    vec2 proxyPx = highPx - lowPx;
    float pixelSolid = pixelWorld * pixelWorld * frameOffAxisCos3(V);
    float spread = opacity * scale * scale / (proxyPx.x * proxyPx.y * pixelSolid);
    // A blended tree: the trapezoid around its hull where it covers fewer pixels than the
    // rectangle and can hold the coverage without clipping it at 1 (so the sum stays exact).
    if (resolved > 0.0 && resolved < 1.0 && hullInFront && TREE_HULL_QUAD != 0) {
        ivec4 x16;
        int pixels;
        if (crownTrapezoid(hull, vec2(lowPx.y, highPx.y), x16, pixels) && float(pixels) < proxyPx.x * proxyPx.y) {
            float spreadTrapezoid = opacity * scale * scale / (float(pixels) * pixelSolid);
            if (spreadTrapezoid <= 1.0) {
                spread = spreadTrapezoid;
                cornersPx = vec2[4](vec2(float(x16.x) / 16.0, lowPx.y), vec2(float(x16.y) / 16.0, lowPx.y),
                                    vec2(float(x16.z) / 16.0, highPx.y), vec2(float(x16.w) / 16.0, highPx.y));
            }
        }
    }
    proxy.corners01 = vec4(cornersPx[0], cornersPx[1]);
    proxy.corners23 = vec4(cornersPx[2], cornersPx[3]);
    proxy.depth = vec4(clipNear.z, clipNear.w, spread, resolved);
    return proxy;
}

#endif
