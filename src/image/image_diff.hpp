#pragma once
// Image comparison in linear values, after OpenImageIO's idiff: RMSE, PSNR, max absolute
// difference, the fraction of pixels over a threshold, and SSIM (Wang et al. 2004) as the
// perceptual metric, plus a heat map of the per-pixel difference.
#include "image/image_file.hpp"

namespace conifer::image {

struct DiffThresholds {
    float fail = 1e-6f;        // a pixel fails when a colour channel differs by more
    float failPercent = 0.0f;  // the comparison fails when more than this % of pixels fail
    float hardFail = 1e30f;    // ... or when any pixel differs by more than this
};

struct DiffResult {
    int width = 0, height = 0;
    double rmse = 0;          // RGB, linear
    double psnrDb = 0;        // 20 log10(1 / rmse); +inf for identical images
    double maxAbs = 0;        // largest channel difference, RGB, linear
    double meanAbs = 0;
    double alphaRmse = 0;
    double failFraction = 0;  // pixels over `fail`, 0..1
    double ssim = 1;          // mean SSIM of sRGB-encoded luma, 11x11 Gaussian window
    bool passed = true;
};

// Throws InputError naming both files when the sizes differ.
DiffResult diffImages(const LinearImage& a, const LinearImage& b, const DiffThresholds& t,
                      const std::string& nameA = "A", const std::string& nameB = "B");

// Heat map: black where equal, through blue, green, yellow, red up to `scale` and beyond.
LinearImage diffHeatMap(const LinearImage& a, const LinearImage& b, float scale);

// SSIM of two single-channel images of the same size (values in [0, 1]): the mean of ssimMap.
double ssim(const std::vector<float>& x, const std::vector<float>& y, int width, int height);
// The SSIM index at each pixel (its 11x11 Gaussian window), row-major: for means over a
// subset of the pixels (the bench's tree mask).
std::vector<float> ssimMap(const std::vector<float>& x, const std::vector<float>& y, int width, int height);
// sRGB-encoded luma per pixel, row-major: what ssim() compares.
std::vector<float> encodedLumaOf(const LinearImage& image);

} // namespace conifer::image
