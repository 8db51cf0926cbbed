#pragma once
// Reading and writing images with OpenImageIO. In memory an image is linear RGBA float,
// rows top to bottom, colour not premultiplied. PNG files are 8-bit sRGB with alpha; EXR
// files are linear half float. Writes go to a temporary file renamed into place, so a
// failed or interrupted write never leaves a truncated file where a good one was.
#include <map>
#include <string>
#include <vector>

namespace conifer::image {

struct LinearImage {
    int width = 0;
    int height = 0;
    std::vector<float> rgba; // width * height * 4
    float* pixel(int x, int y) { return &rgba[(static_cast<size_t>(y) * width + x) * 4]; }
    const float* pixel(int x, int y) const { return &rgba[(static_cast<size_t>(y) * width + x) * 4]; }
};

using Metadata = std::map<std::string, std::string>;

// Format from the extension (.png or .exr); throws InputError for other extensions or an
// unwritable path, naming the path.
void writeImage(const std::string& path, const LinearImage& image, const Metadata& metadata);
LinearImage readImage(const std::string& path); // decodes sRGB files to linear
Metadata readMetadata(const std::string& path);

// What a file holds without decoding its pixels (`conifer info IMAGE`, tests that check
// an image's metadata without OpenImageIO's command-line tools).
struct ImageInfo {
    std::string format; // OpenImageIO's format name: "png", "openexr", ...
    int width = 0;
    int height = 0;
    std::vector<std::string> channelNames;
    std::string pixelType; // per channel: "uint8", "half", "float", ...
    Metadata metadata;     // every attribute, as text
};
ImageInfo readImageInfo(const std::string& path); // throws InputError naming the path

} // namespace conifer::image
