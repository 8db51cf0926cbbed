// The bark's diffuse colour by height (scene key "bark_upper", world::barkDiffuseAt): a Scots
// pine's orange upper stem and crown branches over its grey-brown lower bole. Levels 0-3 shade
// the wood with it per fragment; level 4 takes its mean over the wood (world::meanBarkDiffuse).
// #version-less: #include "lib/bark.glsl" after the #version line.
#ifndef CONIFER_BARK_GLSL
#define CONIFER_BARK_GLSL

// kd at tree-space height yTree: `lower` below bandTree.x, `upper` above bandTree.y, linear
// between (a step at bandTree.x when the band is empty).
vec3 barkDiffuseAt(vec3 lower, vec3 upper, vec2 bandTree, float yTree) {
    float t = bandTree.y > bandTree.x ? clamp((yTree - bandTree.x) / (bandTree.y - bandTree.x), 0.0, 1.0)
                                      : step(bandTree.x, yTree);
    return mix(lower, upper, t);
}

#endif
