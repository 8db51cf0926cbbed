#include "image/image_diff.hpp"

#include "core/error.hpp"
#include "image/color.hpp"

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>

#include <cmath>
#include <limits>

namespace conifer::image {

using namespace OIIO;

namespace {
ImageBuf toImageBuf(const LinearImage& image) {
    ImageBuf buf(ImageSpec(image.width, image.height, 4, TypeDesc::FLOAT));
    buf.set_pixels(ROI(0, image.width, 0, image.height, 0, 1, 0, 4), TypeDesc::FLOAT, image.rgba.data());
    return buf;
}

std::vector<float> encodedLuma(const LinearImage& image) {
    std::vector<float> luma(static_cast<size_t>(image.width) * image.height);
    for (size_t p = 0; p < luma.size(); ++p) {
        const float* c = &image.rgba[p * 4];
        luma[p] = linearToSrgb(0.2126f * c[0] + 0.7152f * c[1] + 0.0722f * c[2]);
    }
    return luma;
}
} // namespace

std::vector<float> ssimMap(const std::vector<float>& x, const std::vector<float>& y, int width, int height) {
    // Gaussian window sigma 1.5, radius 5; C1 = (0.01 L)^2, C2 = (0.03 L)^2 with L = 1.
    constexpr int radius = 5;
    float weights[2 * radius + 1];
    float sum = 0;
    for (int i = -radius; i <= radius; ++i) sum += weights[i + radius] = std::exp(-(i * i) / (2 * 1.5f * 1.5f));
    for (float& w : weights) w /= sum;
    const size_t n = static_cast<size_t>(width) * height;
    // Separable blur of x, y, x^2, y^2, xy, clamped at the borders.
    auto blur = [&](const std::vector<float>& in) {
        std::vector<float> tmp(n), out(n);
        for (int r = 0; r < height; ++r)
            for (int c = 0; c < width; ++c) {
                float s = 0;
                for (int k = -radius; k <= radius; ++k)
                    s += weights[k + radius] * in[static_cast<size_t>(r) * width + std::clamp(c + k, 0, width - 1)];
                tmp[static_cast<size_t>(r) * width + c] = s;
            }
        for (int r = 0; r < height; ++r)
            for (int c = 0; c < width; ++c) {
                float s = 0;
                for (int k = -radius; k <= radius; ++k)
                    s += weights[k + radius] * tmp[static_cast<size_t>(std::clamp(r + k, 0, height - 1)) * width + c];
                out[static_cast<size_t>(r) * width + c] = s;
            }
        return out;
    };
    std::vector<float> xx(n), yy(n), xy(n);
    for (size_t i = 0; i < n; ++i) {
        xx[i] = x[i] * x[i];
        yy[i] = y[i] * y[i];
        xy[i] = x[i] * y[i];
    }
    const auto mx = blur(x), my = blur(y), sxx = blur(xx), syy = blur(yy), sxy = blur(xy);
    constexpr double c1 = 0.01 * 0.01, c2 = 0.03 * 0.03;
    std::vector<float> map(n);
    for (size_t i = 0; i < n; ++i) {
        const double vx = sxx[i] - double(mx[i]) * mx[i];
        const double vy = syy[i] - double(my[i]) * my[i];
        const double cxy = sxy[i] - double(mx[i]) * my[i];
        map[i] = static_cast<float>(((2 * double(mx[i]) * my[i] + c1) * (2 * cxy + c2)) /
                                    ((double(mx[i]) * mx[i] + double(my[i]) * my[i] + c1) * (vx + vy + c2)));
    }
    return map;
}

double ssim(const std::vector<float>& x, const std::vector<float>& y, int width, int height) {
    const std::vector<float> map = ssimMap(x, y, width, height);
    double total = 0;
    for (float v : map) total += v;
    return map.empty() ? 1.0 : total / static_cast<double>(map.size());
}

std::vector<float> encodedLumaOf(const LinearImage& image) { return encodedLuma(image); }

DiffResult diffImages(const LinearImage& a, const LinearImage& b, const DiffThresholds& t,
                      const std::string& nameA, const std::string& nameB) {
    if (a.width != b.width || a.height != b.height) {
        throw InputError(nameA + " vs " + nameB,
                         "images differ in size: " + std::to_string(a.width) + "x" + std::to_string(a.height) +
                             " and " + std::to_string(b.width) + "x" + std::to_string(b.height));
    }
    const ImageBuf A = toImageBuf(a), B = toImageBuf(b);
    const ROI rgb(0, a.width, 0, a.height, 0, 1, 0, 3);
    const ImageBufAlgo::CompareResults c = ImageBufAlgo::compare(A, B, t.fail, t.fail, rgb);
    const ImageBufAlgo::CompareResults ca = ImageBufAlgo::compare(A, B, t.fail, t.fail, ROI(0, a.width, 0, a.height, 0, 1, 3, 4));
    DiffResult r;
    r.width = a.width;
    r.height = a.height;
    r.rmse = c.rms_error;
    r.psnrDb = c.rms_error > 0 ? 20.0 * std::log10(1.0 / c.rms_error) : std::numeric_limits<double>::infinity();
    r.maxAbs = c.maxerror;
    r.meanAbs = c.meanerror;
    r.alphaRmse = ca.rms_error;
    // compare() counts failing channel values; count failing pixels instead.
    const ImageBuf diff = ImageBufAlgo::absdiff(A, B, rgb);
    const ImageBuf worst = ImageBufAlgo::maxchan(diff);
    size_t failing = 0;
    for (ImageBuf::ConstIterator<float> it(worst); !it.done(); ++it) failing += it[0] > t.fail;
    const double pixels = static_cast<double>(a.width) * a.height;
    r.failFraction = pixels > 0 ? static_cast<double>(failing) / pixels : 0.0;
    r.ssim = ssim(encodedLuma(a), encodedLuma(b), a.width, a.height);
    r.passed = r.failFraction * 100.0 <= t.failPercent && r.maxAbs <= t.hardFail;
    return r;
}

LinearImage diffHeatMap(const LinearImage& a, const LinearImage& b, float scale) {
    const ImageBuf A = toImageBuf(a), B = toImageBuf(b);
    const ImageBuf worst = ImageBufAlgo::maxchan(ImageBufAlgo::absdiff(A, B, ROI(0, a.width, 0, a.height, 0, 1, 0, 3)));
    const ImageBuf normalised = ImageBufAlgo::div(worst, scale > 0 ? scale : 1.0f);
    const ImageBuf heat = ImageBufAlgo::color_map(normalised, -1, "turbo");
    LinearImage out{a.width, a.height, std::vector<float>(static_cast<size_t>(a.width) * a.height * 4, 1.0f)};
    std::vector<float> rgb(static_cast<size_t>(a.width) * a.height * 3);
    heat.get_pixels(ROI(0, a.width, 0, a.height, 0, 1, 0, 3), TypeDesc::FLOAT, rgb.data());
    for (size_t p = 0; p < static_cast<size_t>(a.width) * a.height; ++p)
        for (int c = 0; c < 3; ++c) out.rgba[p * 4 + c] = srgbToLinear(rgb[p * 3 + c]);
    return out;
}

} // namespace conifer::image
