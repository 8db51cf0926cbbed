// Image files and comparison metrics: CPU only.
#include "core/error.hpp"
#include "image/color.hpp"
#include "image/image_diff.hpp"
#include "image/image_file.hpp"

#include <cmath>
#include <filesystem>
#include <gtest/gtest.h>

using namespace conifer;
using image::LinearImage;

namespace {
LinearImage gradient(int w, int h) {
    LinearImage img{w, h, std::vector<float>(static_cast<size_t>(w) * h * 4)};
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            float* p = img.pixel(x, y);
            p[0] = float(x) / float(w);
            p[1] = float(y) / float(h);
            p[2] = 0.25f + 0.5f * float((x * 7 + y * 3) % 11) / 11.0f;
            p[3] = 1.0f;
        }
    return img;
}
std::filesystem::path tempPath(const std::string& name) {
    return std::filesystem::temp_directory_path() / ("conifer_test_image_" + std::to_string(::getpid()) + "_" + name);
}
} // namespace

TEST(ColorCpu, SrgbRoundTripsAndMatchesTheStandard) {
    EXPECT_FLOAT_EQ(image::linearToSrgb(0.0f), 0.0f);
    EXPECT_FLOAT_EQ(image::linearToSrgb(1.0f), 1.0f);
    EXPECT_NEAR(image::linearToSrgb(0.5f), 0.735357f, 1e-5f);   // IEC 61966-2-1
    EXPECT_NEAR(image::linearToSrgb(0.002f), 0.02584f, 1e-6f);   // linear toe
    for (float v = 0.0f; v <= 1.0f; v += 0.001f)
        ASSERT_NEAR(image::srgbToLinear(image::linearToSrgb(v)), v, 2e-6f + 1e-5f * v);
    EXPECT_EQ(image::linearToSrgb(NAN), 0.0f);
}

TEST(ImageDiffCpu, IdenticalImagesHaveZeroError) {
    const LinearImage a = gradient(64, 48);
    const auto r = image::diffImages(a, a, {});
    EXPECT_EQ(r.rmse, 0.0);
    EXPECT_EQ(r.maxAbs, 0.0);
    EXPECT_TRUE(std::isinf(r.psnrDb));
    EXPECT_NEAR(r.ssim, 1.0, 1e-9);
    EXPECT_TRUE(r.passed);
}

TEST(ImageDiffCpu, KnownPerturbationGivesExpectedRmse) {
    // Add +d to the red channel of every other pixel: RMSE over RGB = d * sqrt(1/2 * 1/3).
    const LinearImage a = gradient(64, 48);
    LinearImage b = a;
    const float d = 0.05f;
    int changed = 0;
    for (int y = 0; y < 48; ++y)
        for (int x = 0; x < 64; ++x)
            if ((x + y) % 2 == 0) {
                b.pixel(x, y)[0] += d;
                ++changed;
            }
    const auto r = image::diffImages(a, b, {0.01f, 0.0f, 1e30f});
    EXPECT_NEAR(r.rmse, d * std::sqrt(0.5 / 3.0), 1e-6);
    EXPECT_NEAR(r.psnrDb, 20.0 * std::log10(1.0 / (d * std::sqrt(0.5 / 3.0))), 1e-3);
    EXPECT_NEAR(r.maxAbs, d, 1e-6);
    EXPECT_NEAR(r.failFraction, 0.5, 1e-9);
    EXPECT_FALSE(r.passed);
    EXPECT_LT(r.ssim, 1.0);
    const auto lenient = image::diffImages(a, b, {0.01f, 60.0f, 1e30f});
    EXPECT_TRUE(lenient.passed) << "50 % failing pixels are under a 60 % allowance";
    const auto hard = image::diffImages(a, b, {0.01f, 60.0f, 0.04f});
    EXPECT_FALSE(hard.passed) << "hard-fail catches any pixel over 0.04";
}

TEST(ImageDiffCpu, DifferentSizesAreAClearError) {
    try {
        image::diffImages(gradient(10, 10), gradient(12, 10), {}, "a.png", "b.png");
        FAIL();
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("10x10 and 12x10"), std::string::npos) << e.what();
    }
}

TEST(ImageDiffCpu, SsimDropsWithNoise) {
    const LinearImage a = gradient(64, 64);
    LinearImage small = a, large = a;
    for (size_t i = 0; i < a.rgba.size(); i += 4)
        for (int c = 0; c < 3; ++c) {
            const float n = float((i * 2654435761u >> 7) % 1000) / 1000.0f - 0.5f;
            small.rgba[i + c] = std::clamp(a.rgba[i + c] + 0.01f * n, 0.0f, 1.0f);
            large.rgba[i + c] = std::clamp(a.rgba[i + c] + 0.2f * n, 0.0f, 1.0f);
        }
    const double s1 = image::diffImages(a, small, {}).ssim, s2 = image::diffImages(a, large, {}).ssim;
    EXPECT_GT(s1, s2);
    EXPECT_GT(s1, 0.9);
    EXPECT_LT(s2, 0.9);
}

TEST(ImageFileCpu, PngAndExrRoundTripWithMetadata) {
    const LinearImage a = gradient(33, 17); // odd width: no row-alignment slack
    const auto png = tempPath("a.png"), exr = tempPath("a.exr");
    image::writeImage(png.string(), a, {{"conifer:scene_hash", "0123abcd"}});
    image::writeImage(exr.string(), a, {{"conifer:scene_hash", "0123abcd"}});
    const LinearImage p = image::readImage(png.string()), e = image::readImage(exr.string());
    ASSERT_EQ(p.width, 33);
    ASSERT_EQ(p.height, 17);
    // 8-bit sRGB quantisation: at most half a code value, in linear terms < 0.5/255 * slope.
    EXPECT_LT(image::diffImages(a, p, {}).maxAbs, 0.0075);
    EXPECT_LT(image::diffImages(a, e, {}).maxAbs, 1e-3) << "half float";
    EXPECT_EQ(image::readMetadata(png.string()).at("conifer:scene_hash"), "0123abcd");
    EXPECT_EQ(image::readMetadata(exr.string()).at("conifer:scene_hash"), "0123abcd");
    std::filesystem::remove(png);
    std::filesystem::remove(exr);
}

TEST(ImageFileCpu, BadPathsAreInputErrorsAndLeaveNothing) {
    const LinearImage a = gradient(4, 4);
    EXPECT_THROW(image::writeImage("/nonexistent-dir/x.png", a, {}), InputError);
    EXPECT_THROW(image::writeImage(tempPath("x.bmp").string(), a, {}), InputError);
    EXPECT_THROW(image::readImage(tempPath("missing.png").string()), InputError);
}
