#include "bench/tree_metrics.hpp"

#include "core/error.hpp"
#include "image/image_diff.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <sstream>

namespace conifer::bench {

namespace {

void requireSameSize(const image::LinearImage& a, const image::LinearImage& b, const char* what) {
    if (a.width != b.width || a.height != b.height)
        throw InputError(what, "images differ in size: " + std::to_string(a.width) + "x" +
                                   std::to_string(a.height) + " and " + std::to_string(b.width) +
                                   "x" + std::to_string(b.height));
}

void requireMask(const image::LinearImage& a, const TreeMask& m) {
    if (a.width != m.width || a.height != m.height)
        throw InputError("tree mask", "mask is " + std::to_string(m.width) + "x" +
                                          std::to_string(m.height) + ", image " +
                                          std::to_string(a.width) + "x" + std::to_string(a.height));
}

double treeSignal(const image::LinearImage& img, const image::LinearImage& background) {
    double s = 0;
    for (int y = 0; y < img.height; ++y)
        for (int x = 0; x < img.width; ++x)
            s += linearLuma(img.pixel(x, y)) - linearLuma(background.pixel(x, y));
    return s;
}

} // namespace

TreeMask treeMask(const image::LinearImage& reference, const image::LinearImage& withoutTrees,
                  float threshold) {
    requireSameSize(reference, withoutTrees, "tree mask: reference vs reference without trees");
    TreeMask m;
    m.width = reference.width;
    m.height = reference.height;
    m.covered.assign(static_cast<std::size_t>(m.width) * m.height, 0);
    for (int y = 0; y < m.height; ++y)
        for (int x = 0; x < m.width; ++x) {
            const float* a = reference.pixel(x, y);
            const float* b = withoutTrees.pixel(x, y);
            float worst = 0;
            for (int c = 0; c < 3; ++c)
                worst = std::max(worst, std::abs(a[c] - b[c]));
            if (worst > threshold) {
                m.covered[static_cast<std::size_t>(y) * m.width + x] = 1;
                ++m.count;
            }
        }
    return m;
}

TreeMask maskUnion(const TreeMask& a, const TreeMask& b) {
    if (a.width != b.width || a.height != b.height)
        throw InputError("tree mask", "masks differ in size");
    TreeMask m = a;
    m.count = 0;
    for (std::size_t i = 0; i < m.covered.size(); ++i) {
        m.covered[i] = a.covered[i] | b.covered[i];
        m.count += m.covered[i];
    }
    return m;
}

image::LinearImage blockAverage(const image::LinearImage& img, int block) {
    if (block < 1) throw InputError("block average", "block must be at least 1 pixel");
    image::LinearImage out;
    out.width = (img.width + block - 1) / block;
    out.height = (img.height + block - 1) / block;
    out.rgba.assign(static_cast<std::size_t>(out.width) * out.height * 4, 0.0f);
    for (int by = 0; by < out.height; ++by)
        for (int bx = 0; bx < out.width; ++bx) {
            double sum[4] = {0, 0, 0, 0};
            int n = 0;
            for (int y = by * block; y < std::min(img.height, (by + 1) * block); ++y)
                for (int x = bx * block; x < std::min(img.width, (bx + 1) * block); ++x, ++n)
                    for (int c = 0; c < 4; ++c) sum[c] += img.pixel(x, y)[c];
            for (int c = 0; c < 4; ++c) out.pixel(bx, by)[c] = static_cast<float>(sum[c] / n);
        }
    return out;
}

TreeMask blockMask(const TreeMask& m, int block) {
    if (block < 1) throw InputError("block mask", "block must be at least 1 pixel");
    TreeMask out;
    out.width = (m.width + block - 1) / block;
    out.height = (m.height + block - 1) / block;
    out.covered.assign(static_cast<std::size_t>(out.width) * out.height, 0);
    for (int y = 0; y < m.height; ++y)
        for (int x = 0; x < m.width; ++x)
            if (m.covered[static_cast<std::size_t>(y) * m.width + x])
                out.covered[static_cast<std::size_t>(y / block) * out.width + x / block] = 1;
    for (unsigned char c : out.covered) out.count += c;
    return out;
}

TreeErrorSums& TreeErrorSums::operator+=(const TreeErrorSums& o) {
    pixels += o.pixels;
    squaredError += o.squaredError;
    squaredAlphaError += o.squaredAlphaError;
    ssim += o.ssim;
    signalImage += o.signalImage;
    signalReference += o.signalReference;
    return *this;
}

double TreeErrorSums::rmse() const {
    return pixels ? std::sqrt(squaredError / (3.0 * double(pixels))) : NAN;
}

double TreeErrorSums::psnrDb() const {
    const double e = rmse();
    return std::isnan(e) ? NAN : e > 0 ? 20.0 * std::log10(1.0 / e) : INFINITY;
}

double TreeErrorSums::meanSsim() const {
    return pixels ? ssim / double(pixels) : NAN;
}

double TreeErrorSums::alphaRmse() const {
    return pixels ? std::sqrt(squaredAlphaError / double(pixels)) : NAN;
}

double TreeErrorSums::signalError() const {
    return signalReference != 0 ? signalImage / signalReference - 1.0 : NAN;
}

TreeErrorSums treeErrorSums(const image::LinearImage& img,
                            const image::LinearImage& imgWithoutTrees,
                            const image::LinearImage& ref,
                            const image::LinearImage& refWithoutTrees, const TreeMask& mask) {
    requireSameSize(img, ref, "tree error: image vs reference");
    requireSameSize(img, imgWithoutTrees, "tree error: image vs image without trees");
    requireSameSize(ref, refWithoutTrees, "tree error: reference vs reference without trees");
    requireMask(img, mask);
    TreeErrorSums s;
    const std::vector<float> map =
        image::ssimMap(image::encodedLumaOf(img), image::encodedLumaOf(ref), img.width, img.height);
    for (int y = 0; y < img.height; ++y)
        for (int x = 0; x < img.width; ++x) {
            const std::size_t i = static_cast<std::size_t>(y) * img.width + x;
            if (!mask.covered[i])
                continue;
            const float* a = img.pixel(x, y);
            const float* b = ref.pixel(x, y);
            for (int c = 0; c < 3; ++c)
                s.squaredError += double(a[c] - b[c]) * double(a[c] - b[c]);
            s.squaredAlphaError += double(a[3] - b[3]) * double(a[3] - b[3]);
            s.ssim += map[i];
            ++s.pixels;
        }
    // The signal over the whole frame, not the mask: a level that spills light or coverage
    // outside the reference's trees counts too (the reference has none there, by the mask).
    s.signalImage = treeSignal(img, imgWithoutTrees);
    s.signalReference = treeSignal(ref, refWithoutTrees);
    return s;
}

double frameChangeSum(const image::LinearImage& a, const image::LinearImage& b,
                      const TreeMask& mask) {
    requireSameSize(a, b, "flicker: consecutive frames");
    requireMask(a, mask);
    double s = 0;
    for (int y = 0; y < a.height; ++y)
        for (int x = 0; x < a.width; ++x)
            if (mask.covered[static_cast<std::size_t>(y) * a.width + x])
                s += std::abs(linearLuma(b.pixel(x, y)) - linearLuma(a.pixel(x, y)));
    return s;
}

bool alphaVaries(const image::LinearImage& reference) {
    for (std::size_t i = 3; i < reference.rgba.size(); i += 4)
        if (reference.rgba[i] < 1.0f - 1e-3f)
            return true;
    return false;
}

std::string gpuTimeNullReason(const std::string& glRenderer, double gpuMs, double wallMs) {
    if (std::isnan(gpuMs))
        return "no GL_TIMESTAMP queries on this driver";
    std::string lower = glRenderer;
    std::transform(lower.begin(), lower.end(), lower.begin(),
                   [](unsigned char c) { return std::tolower(c); });
    std::ostringstream why;
    why.precision(3);
    for (const char* software :
         {"llvmpipe", "softpipe", "lavapipe", "swiftshader", "software rasterizer"}) {
        if (lower.find(software) != std::string::npos) {
            why << software
                << " (a software rasteriser) takes GL_TIMESTAMP when a command is submitted, not "
                   "when "
                << "it runs: the pair does not bracket the frame's work (it read " << gpuMs
                << " ms for a " << wallMs << " ms frame)";
            return why.str();
        }
    }
    // The timestamps are inside the frame and the wall time ends after glFinish.
    if (gpuMs > 1.1 * wallMs + 0.1) {
        why << "GPU time " << gpuMs << " ms exceeds the frame's wall time " << wallMs
            << " ms with glFinish: the timestamps do not bracket the work";
        return why.str();
    }
    return "";
}

} // namespace conifer::bench
