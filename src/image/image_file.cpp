#include "image/image_file.hpp"

#include "core/error.hpp"
#include "image/color.hpp"

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imageio.h>

#include <cmath>
#include <filesystem>
#include <unistd.h>

namespace conifer::image {

namespace fs = std::filesystem;
using namespace OIIO;

namespace {
std::string extensionOf(const std::string& path) {
    std::string ext = fs::path(path).extension().string();
    for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return ext;
}
} // namespace

void writeImage(const std::string& path, const LinearImage& image, const Metadata& metadata) {
    const std::string ext = extensionOf(path);
    if (ext != ".png" && ext != ".exr") {
        throw InputError(path, "output must end in .png (8-bit sRGB) or .exr (linear half float)");
    }
    const bool png = ext == ".png";
    ImageSpec spec(image.width, image.height, 4, png ? TypeDesc::UINT8 : TypeDesc::HALF);
    spec.attribute("oiio:ColorSpace", png ? "sRGB" : "Linear");
    for (const auto& [key, value] : metadata) spec.attribute(key, value);

    std::vector<float> encoded(image.rgba.size());
    for (size_t i = 0; i < image.rgba.size(); i += 4) {
        for (int c = 0; c < 3; ++c) {
            const float v = image.rgba[i + c];
            encoded[i + c] = png ? linearToSrgb(v) : (std::isfinite(v) ? v : 0.0f);
        }
        encoded[i + 3] = std::clamp(image.rgba[i + 3], 0.0f, 1.0f);
    }
    // The temporary file keeps the extension so the writer is chosen by format.
    const fs::path target(path);
    const fs::path temp = target.parent_path() /
                          ("." + target.stem().string() + ".tmp" + std::to_string(::getpid()) + ext);
    auto out = ImageOutput::create(temp.string());
    if (!out) throw InputError(path, "no image writer for this format: " + OIIO::geterror());
    if (!out->open(temp.string(), spec)) {
        throw InputError(path, "cannot write image: " + out->geterror());
    }
    const bool ok = out->write_image(TypeDesc::FLOAT, encoded.data());
    const bool closed = out->close();
    if (!ok || !closed) {
        std::error_code ec;
        fs::remove(temp, ec);
        throw InputError(path, "writing image failed: " + out->geterror());
    }
    std::error_code ec;
    fs::rename(temp, target, ec);
    if (ec) {
        fs::remove(temp, ec);
        throw InputError(path, "cannot move the finished image into place: " + ec.message());
    }
}

LinearImage readImage(const std::string& path) {
    auto in = ImageInput::open(path);
    if (!in) throw InputError(path, "cannot read image: " + OIIO::geterror());
    const ImageSpec& spec = in->spec();
    if (spec.width <= 0 || spec.height <= 0 || spec.width > 65536 || spec.height > 65536)
        throw InputError(path, "unsupported image size");
    std::vector<float> pixels(static_cast<size_t>(spec.width) * spec.height * spec.nchannels);
    if (!in->read_image(0, 0, 0, spec.nchannels, TypeDesc::FLOAT, pixels.data())) {
        throw InputError(path, "cannot decode image: " + in->geterror());
    }
    const std::string colorSpace = spec.get_string_attribute("oiio:ColorSpace", "");
    const bool isSrgb = colorSpace == "sRGB" || (spec.format == TypeDesc::UINT8 && colorSpace.empty());
    LinearImage image{spec.width, spec.height, std::vector<float>(static_cast<size_t>(spec.width) * spec.height * 4, 1.0f)};
    const int nc = spec.nchannels;
    for (size_t p = 0; p < static_cast<size_t>(spec.width) * spec.height; ++p) {
        for (int c = 0; c < 3; ++c) {
            const float v = pixels[p * nc + std::min(c, std::max(0, std::min(nc, 3) - 1))];
            image.rgba[p * 4 + c] = isSrgb ? srgbToLinear(v) : v;
        }
        image.rgba[p * 4 + 3] = nc >= 4 ? pixels[p * nc + 3] : 1.0f;
    }
    in->close();
    return image;
}

Metadata readMetadata(const std::string& path) { return readImageInfo(path).metadata; }

ImageInfo readImageInfo(const std::string& path) {
    auto in = ImageInput::open(path);
    if (!in) throw InputError(path, "cannot read image: " + OIIO::geterror());
    const ImageSpec& spec = in->spec();
    ImageInfo info{in->format_name(), spec.width, spec.height, spec.channelnames, spec.format.c_str(), {}};
    for (const auto& p : spec.extra_attribs) info.metadata[p.name().string()] = p.get_string();
    return info;
}

} // namespace conifer::image
