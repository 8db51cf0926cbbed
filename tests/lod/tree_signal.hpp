#pragma once
// The tree's own contribution to an image (tests/lod): its luma summed over the pixels minus
// the background's, so that the relative error of two renders' signals is the error of the
// tree's integrated colour.
#include "image/image_file.hpp"

namespace conifer::lodtest {

inline double signalLuma(const float* p) { return 0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2]; }

inline double treeSignal(const image::LinearImage& img, const image::LinearImage& bg) {
    double s = 0;
    for (int y = 0; y < img.height; ++y)
        for (int x = 0; x < img.width; ++x) s += signalLuma(img.pixel(x, y)) - signalLuma(bg.pixel(x, y));
    return s;
}

} // namespace conifer::lodtest
