// The crown overlap of levels 2 and 3 (render/crown_overlap.hpp, computed once per prototype
// at start-up): the scale of each cone sprite's (level 2) or unresolved twig strip's (level 3)
// alpha for which the crown's twigs, blended as independent layers over whole pixels, cover
// the crown's union resolved below the pixel (the twigs of one whorl seen edge-on project into
// one sub-pixel band: their overlap is correlated, not independent). Per elevation of the
// direction to the eye (instances turn about +Y only, so it is the same in tree space) and
// pixel footprint over the twig radius R = l sin(phi), and per azimuth cell of the direction
// to the eye in tree space (a crown is not the same all round); read as
// render::crownOverlapScale reads it (linear in the elevation, the azimuth (periodic) and log2
// of the footprint, clamped).
#ifndef CONIFER_LOD_CROWN_OVERLAP_GLSL
#define CONIFER_LOD_CROWN_OVERLAP_GLSL

// render::kCrownOverlapViews, kCrownOverlapAzimuthCells, kCrownOverlapFootprints,
// kCrownOverlapFootprint0.
#define CROWN_OVERLAP_VIEWS 13
#define CROWN_OVERLAP_AZIMUTHS 8
#define CROWN_OVERLAP_FOOTPRINTS 9
#define CROWN_OVERLAP_FOOTPRINT0 0.5
#ifndef uCrownOverlap // the level programs read it from the prototype's record (lod/lod_prototype.glsl)
uniform float uCrownOverlap[CROWN_OVERLAP_VIEWS * CROWN_OVERLAP_AZIMUTHS * CROWN_OVERLAP_FOOTPRINTS];
#endif

// dirToEyeTree: unit, tree space (the elevation, and the azimuth atan(z, x) about +Y).
float crownOverlapAt(int e, int a, int j) {
    return uCrownOverlap[(e * CROWN_OVERLAP_AZIMUTHS + a) * CROWN_OVERLAP_FOOTPRINTS + j];
}

float crownOverlapScale(vec3 dirToEyeTree, float pixelOverR) {
    float elevation = asin(clamp(dirToEyeTree.y, -1.0, 1.0));
    float x = clamp((elevation / 3.14159265 + 0.5) * float(CROWN_OVERLAP_VIEWS - 1), 0.0, float(CROWN_OVERLAP_VIEWS - 1));
    float y = clamp(log2(max(pixelOverR, 1e-30) / CROWN_OVERLAP_FOOTPRINT0), 0.0, float(CROWN_OVERLAP_FOOTPRINTS - 1));
    // The azimuth in cells, periodic (atan(0, 0) is undefined: straight above, any cell).
    float horizontal = length(dirToEyeTree.xz);
    float z = horizontal > 1e-6 ? atan(dirToEyeTree.z, dirToEyeTree.x) / 6.28318531 * float(CROWN_OVERLAP_AZIMUTHS) : 0.0;
    z -= float(CROWN_OVERLAP_AZIMUTHS) * floor(z / float(CROWN_OVERLAP_AZIMUTHS));
    int i = min(int(x), CROWN_OVERLAP_VIEWS - 2), j = min(int(y), CROWN_OVERLAP_FOOTPRINTS - 2);
    int a0 = min(int(z), CROWN_OVERLAP_AZIMUTHS - 1), a1 = (a0 + 1) % CROWN_OVERLAP_AZIMUTHS;
    float fx = x - float(i), fy = y - float(j), fz = z - float(a0);
    float s[4];
    for (int k = 0; k < 4; ++k) {
        int e = i + k / 2, f = j + k % 2;
        s[k] = mix(crownOverlapAt(e, a0, f), crownOverlapAt(e, a1, f), fz);
    }
    return mix(mix(s[0], s[1], fy), mix(s[2], s[3], fy), fx);
}

// The same for a world-space direction to the eye of an instance turned by rotationY about +Y
// (tree/tree_instances.glsl's treeDirToWorld, inverted).
float crownOverlapScaleWorld(vec3 dirToEyeWorld, float rotationY, float pixelOverR) {
    float c = cos(rotationY), s = sin(rotationY);
    vec3 d = vec3(c * dirToEyeWorld.x - s * dirToEyeWorld.z, dirToEyeWorld.y, s * dirToEyeWorld.x + c * dirToEyeWorld.z);
    return crownOverlapScale(d, pixelOverR);
}

#endif
