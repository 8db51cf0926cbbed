#pragma once
// The bench's errors on the trees (issue #16), without GL. A frame of the bench scenes is
// mostly terrain and sky, where every policy draws the same pixels, so whole-image errors
// cannot tell the levels apart. Everything here is measured on the pixels the trees cover in
// the reference: the tree mask, from the level-0 reference and the same view rendered
// without trees (same samples, so the two agree exactly wherever no tree is seen; the
// terrain receives no tree shadow).
//   - tree RMSE / PSNR: linear RGB over the mask pixels only;
//   - tree SSIM: the mean of the SSIM map (image/image_diff.hpp) over the mask pixels;
//   - tree signal: sum over the frame of luma(image) - luma(image without trees), each image
//     against its own background (tests/lod/test_lod_tree_error's measure): how much light
//     and coverage the trees take away from or add to the background; its relative error
//     says whether a level's trees are too dense or too light, where RMSE only says "wrong";
//   - flicker: the mean absolute frame-to-frame change of luma over the tree pixels of two
//     consecutive frames of a camera motion.
#include "image/image_file.hpp"

#include <cstddef>
#include <string>
#include <vector>

namespace conifer::bench {

// A pixel is a tree pixel when the trees change the reference by more than this in some
// colour channel (linear radiance). Where no tree is seen the two references are equal to the
// bit (same renderer, same samples, both through the cache's half floats); a pixel that one
// needle of a 16-sample reference touches changes by ~1e-2, so the threshold only keeps out
// values that round differently.
constexpr float kTreeMaskThreshold = 1e-3f;

struct TreeMask {
    int width = 0, height = 0;
    std::vector<unsigned char> covered; // row-major, 1 = tree pixel
    std::size_t count = 0;              // tree pixels
    double fraction() const {
        return covered.empty() ? 0.0 : double(count) / double(covered.size());
    }
};

// Throws InputError when the sizes differ.
TreeMask treeMask(const image::LinearImage& reference,
                  const image::LinearImage& referenceWithoutTrees,
                  float threshold = kTreeMaskThreshold);
// Pixels in either mask (the tree pixels of two consecutive frames).
TreeMask maskUnion(const TreeMask& a, const TreeMask& b);

// The model error at a coarser scale: each image box-averaged over block x block pixels (the
// last row and column of blocks average the pixels they hold), and the mask a block is in when
// any of its pixels is. A reference of few samples a pixel keeps level 0's sub-pixel needle
// noise (about its 1-spp error / sqrt(spp) per pixel), a floor under every analytic level's
// model error; averaging uncorrelated pixel noise over a 4x4 block divides it by about 4 and
// keeps a level's smooth errors (too dense, too light a crown).
constexpr int kModelErrorBlock = 4;
image::LinearImage blockAverage(const image::LinearImage& image, int block);
TreeMask blockMask(const TreeMask& mask, int block);

// Linear luma, Rec. 709 weights (as the LOD tests' tree signal).
inline double linearLuma(const float* rgba) {
    return 0.2126 * rgba[0] + 0.7152 * rgba[1] + 0.0722 * rgba[2];
}

// Sums over the tree pixels of one view, to pool over views before the ratios are taken.
struct TreeErrorSums {
    std::size_t pixels = 0;       // mask pixels
    double squaredError = 0;      // sum over mask pixels and RGB of (image - reference)^2
    double squaredAlphaError = 0; // the same for alpha
    double ssim = 0;              // sum over mask pixels of the SSIM map
    double signalImage = 0;       // tree signal of the image (own background)
    double signalReference = 0;   // tree signal of the reference

    TreeErrorSums& operator+=(const TreeErrorSums& o);
    double rmse() const;     // NaN for no pixels
    double psnrDb() const;   // 20 log10(1 / rmse): peak 1 in linear radiance; +inf when equal
    double meanSsim() const; // NaN for no pixels
    double alphaRmse() const;
    double
    signalError() const; // signalImage / signalReference - 1; NaN when the reference has none
};

// `image` and `imageWithoutTrees`: the policy's frame and its own background (same camera,
// same samples per pixel); `reference` and `referenceWithoutTrees` the level-0 ones the
// mask was made from. Throws InputError when sizes differ.
TreeErrorSums treeErrorSums(const image::LinearImage& image,
                            const image::LinearImage& imageWithoutTrees,
                            const image::LinearImage& reference,
                            const image::LinearImage& referenceWithoutTrees, const TreeMask& mask);

// Sum over the mask pixels of |luma(b) - luma(a)| (linear), for the flicker of a frame pair;
// divide by mask.count (pooled over pairs) for the mean.
double frameChangeSum(const image::LinearImage& a, const image::LinearImage& b,
                      const TreeMask& mask);

// Whether alpha means something in the reference: some pixel is not opaque. The shipped
// scenes draw a sky behind everything (alpha 1 at every pixel), so it does not there.
bool alphaVaries(const image::LinearImage& reference);

// Why GPU time cannot be trusted on this driver, or "" when it can. Software rasterisers
// (llvmpipe, softpipe, lavapipe, SwiftShader) take GL_TIMESTAMP when a command is submitted,
// not when it runs, so the pair does not bracket the frame's work; a GPU time longer than the
// frame's wall time with glFinish cannot bracket it either. `gpuMsMedian` NaN: no queries.
std::string gpuTimeNullReason(const std::string& glRenderer, double gpuMsMedian,
                              double wallMsMedian);

} // namespace conifer::bench
