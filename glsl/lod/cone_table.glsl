// The table of a prototype's cone halves (render/lod_pass.cpp fills it once with
// lod/cone_table.comp, lod/cone_point.vert samples it): per cell of
//   theta_V in [0, pi]  (view direction to the cone axis; cell centres, so V is never on
//                        the axis, where the front/back split is arbitrary),
//   theta_L in [0, pi]  (light direction to the axis; end points),
//   dAzimuth in [0, pi] (azimuth of L about the axis from V's; the cone is symmetric under
//                        the mirror through axis and V, so -dAzimuth gives the same),
// vec4(front diffuse, back diffuse, front specular, back specular) of needleConeHalfNodes
// (lib/cone.glsl, seed Eq 6, 8 per unit l A) for the prototype's phi and shininess.
#ifndef CONIFER_CONE_TABLE_GLSL
#define CONIFER_CONE_TABLE_GLSL

#define CONE_TABLE_VIEW 24
#define CONE_TABLE_LIGHT 24
#define CONE_TABLE_AZIMUTH 16
#define CONE_TABLE_BINDING 5

#ifndef CONE_TABLE_BASE // lod/lod_prototype.glsl: the prototype's first cell
#define CONE_TABLE_BASE 0
#endif

int coneTableIndex(int iv, int il, int ia) {
    return CONE_TABLE_BASE + (ia * CONE_TABLE_LIGHT + il) * CONE_TABLE_VIEW + iv;
}

// Continuous cell coordinates of (theta_V, theta_L, dAzimuth), clamped to the table.
vec3 coneTableCoord(float thetaV, float thetaL, float dAzimuth) {
    return vec3(clamp(thetaV / PI * float(CONE_TABLE_VIEW) - 0.5, 0.0, float(CONE_TABLE_VIEW - 1)),
                clamp(thetaL / PI * float(CONE_TABLE_LIGHT - 1), 0.0, float(CONE_TABLE_LIGHT - 1)),
                clamp(dAzimuth / PI * float(CONE_TABLE_AZIMUTH - 1), 0.0, float(CONE_TABLE_AZIMUTH - 1)));
}

#endif
