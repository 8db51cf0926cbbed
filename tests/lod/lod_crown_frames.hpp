#pragma once
// Frames of level 4's crowns drawn one way or another (lod.crown_occlusion, lod.crown_resolution),
// shared by the tree-layer tests (test_gpu_lod.cpp, test_tree_layer_resolution.cpp,
// test_footprint_march.cpp).
#include <algorithm>
#include <cmath>
#include <string>

#include "image/image_file.hpp"
#include "render/camera.hpp"
#include "render/frame_renderer.hpp"
#include "render/render_target.hpp"
#include "scene/scene.hpp"

// The frame of `r` at `cam` at `level`, level 4's crowns drawn as `mode` says, at `resolution`
// of the image's per axis (1: full).
inline conifer::image::LinearImage renderCrowns(conifer::render::FrameRenderer& r, const conifer::scene::Scene& s,
                                                const std::string& level, const std::string& mode,
                                                const conifer::render::CameraView& cam,
                                                conifer::render::RenderTarget& target, double resolution = 1.0) {
    conifer::scene::LodSettings lod = s.lod;
    lod.level = level;
    lod.crownOcclusion = mode;
    lod.crownResolution = resolution;
    r.setLod(lod);
    r.render(cam, target);
    return target.read();
}

// The scene without its trees: the background a tree signal is taken against (tree_signal.hpp).
inline conifer::scene::Scene withoutTrees(conifer::scene::Scene s) {
    s.forest.count = 0;
    s.forest.trees.clear();
    return s;
}

// The largest difference of any channel, alpha included.
inline double maxAbsDifference(const conifer::image::LinearImage& a, const conifer::image::LinearImage& b) {
    double m = 0;
    for (std::size_t i = 0; i < a.rgba.size(); ++i) m = std::max(m, static_cast<double>(std::abs(a.rgba[i] - b.rgba[i])));
    return m;
}
