// Level 4's proxy (lod/tree_volume.vert, .frag): the prototype's tables (render/lod_tree.hpp)
// and its uniforms, shared by both stages.
#ifndef CONIFER_LOD_TREE_VOLUME_GLSL
#define CONIFER_LOD_TREE_VOLUME_GLSL

#include "lib/frame.glsl"
#include "lib/tree.glsl"
#include "tree/tree_instances.glsl"

layout(binding = 0) uniform sampler3D uDensity;    // (ρ_twig, ρ_wood), area per volume
layout(binding = 1) uniform sampler2D uDirections; // (G_twig, sky_twig, G_wood, sky_wood)(V)
layout(binding = 2) uniform sampler2D uOpacity;    // (A(V) tree units^2, twig share of it)
layout(binding = 3) uniform sampler3D uLight;      // (twig diffuse, twig specular, wood diffuse, wood specular)(V, L)
layout(binding = 5) uniform sampler3D uOccupancy;  // non-zero where a block of the density grid holds density (unit 4: sky occlusion)

uniform vec3 uGridMin;
uniform vec3 uGridMax;
uniform float uGridCell;
uniform vec4 uSphere; // xyz centre (tree space), w radius
uniform int uOccupancyBlock; // density cells per occupancy block, on a side

TreeVolume treeVolume() { return TreeVolume(uGridMin, uGridMax, uGridCell); }

// World direction -> tree space (the inverse of treeDirToWorld).
vec3 worldDirToTree(TreeInstanceGpu t, vec3 d) {
    float c = cos(t.tintRotation.a), s = sin(t.tintRotation.a);
    return vec3(c * d.x - s * d.z, d.y, s * d.x + c * d.z);
}

// The crown's hull (render/lod_tree.hpp treeCrownHull): rings about the trunk's axis,
// (height, radius of the circumscribed TREE_CROWN_RING_POINTS-gon), lowest first. The
// proxy of a marched tree is a quad fitted around its projection (lod/tree_volume.vert), and
// a blended one's rectangle is clipped to the hull's; TREE_HULL_QUAD 0 keeps the grid box's
// rectangle alone (tests/lod/test_lod_tree draws both: the same pixels, fewer fragments).
#define TREE_HULL_QUAD 1
#define TREE_CROWN_RINGS 6
#define TREE_CROWN_RING_POINTS 8
uniform vec2 uCrownRings[TREE_CROWN_RINGS];

// Below TREE_RESOLVED_PX0 pixels across (its bounding sphere) the tree is drawn with its
// integrated coverage (uOpacity) spread over a square of whole pixels, TREE_TINY_FILL of
// the sphere's diameter (the crown fills about that much of it); above TREE_RESOLVED_PX1 ray
// marched per pixel; blended in between. The march alone, one ray per pixel, lets a tree of
// a few pixels sparkle as it moves (1 spp, sub-pixel shifts: -20…+29 % coverage at 6 px,
// -26…+16 % at 16 px; tests/lod/test_lod_tree), the integrated square does not (±0.03 %).
#define TREE_RESOLVED_PX0 4.0
#define TREE_RESOLVED_PX1 8.0
#define TREE_TINY_FILL 0.6

// The fragments' march stops once the eye ray's transmittance is below this: what lies behind
// can change the pixel by at most 0.1 % of its light (1/4 of an 8-bit step at full white).
#define TREE_OPAQUE_TRANSMITTANCE 1e-3

#endif
