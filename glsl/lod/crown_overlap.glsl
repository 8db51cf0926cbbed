// The crown overlap of levels 2 and 3 (render/crown_overlap.hpp, computed once per prototype
// at start-up): the scale of each cone sprite's (level 2) or unresolved twig strip's (level 3)
// alpha for which the crown's twigs, blended as independent layers over whole pixels, cover
// the crown's union resolved below the pixel (the twigs of one whorl seen edge-on project into
// one sub-pixel band: their overlap is correlated, not independent). Per elevation of the
// direction to the eye (instances turn about +Y only, so it is the same in tree space) and
// pixel footprint over the twig radius R = l sin(phi); read as render::crownOverlapScale reads
// it (bilinear in the elevation and log2 of the footprint, clamped).
#ifndef CONIFER_LOD_CROWN_OVERLAP_GLSL
#define CONIFER_LOD_CROWN_OVERLAP_GLSL

// render::kCrownOverlapViews, kCrownOverlapFootprints, kCrownOverlapFootprint0.
#define CROWN_OVERLAP_VIEWS 13
#define CROWN_OVERLAP_FOOTPRINTS 9
#define CROWN_OVERLAP_FOOTPRINT0 0.5
#ifndef uCrownOverlap // the level programs read it from the prototype's record (lod/lod_prototype.glsl)
uniform float uCrownOverlap[CROWN_OVERLAP_VIEWS * CROWN_OVERLAP_FOOTPRINTS];
#endif

float crownOverlapScale(float sinElevation, float pixelOverR) {
    float elevation = asin(clamp(sinElevation, -1.0, 1.0));
    float x = clamp((elevation / 3.14159265 + 0.5) * float(CROWN_OVERLAP_VIEWS - 1), 0.0, float(CROWN_OVERLAP_VIEWS - 1));
    float y = clamp(log2(max(pixelOverR, 1e-30) / CROWN_OVERLAP_FOOTPRINT0), 0.0, float(CROWN_OVERLAP_FOOTPRINTS - 1));
    int i = min(int(x), CROWN_OVERLAP_VIEWS - 2), j = min(int(y), CROWN_OVERLAP_FOOTPRINTS - 2);
    float fx = x - float(i), fy = y - float(j);
    int e = i * CROWN_OVERLAP_FOOTPRINTS + j;
    return mix(mix(uCrownOverlap[e], uCrownOverlap[e + 1], fy),
               mix(uCrownOverlap[e + CROWN_OVERLAP_FOOTPRINTS], uCrownOverlap[e + CROWN_OVERLAP_FOOTPRINTS + 1], fy), fx);
}

#endif
