#pragma once
// Level-0 references (explicit needles, many jittered samples per pixel) cached on disk, so
// that a second bench run measures only the policies. A reference is identified by what
// decides its pixels: the scene file's bytes, the bytes of each grammar it grows, the
// camera, the size, the sample count and the GL renderer string. Its file is
// <dir>/<fnv1a-64 of that key>.exr (linear half float); the key itself is stored in the
// file's metadata and checked on load, so a hash collision renders afresh instead of
// comparing against the wrong image. A change to the renderer's code is not in the key:
// delete the folder (or pass --no-cache) after one.
#include "image/image_file.hpp"
#include "render/camera.hpp"
#include "scene/scene.hpp"

#include <filesystem>
#include <functional>
#include <string>

namespace conifer::bench {

// The key text (human-readable; see above). No GL.
// `level`: the level the reference is drawn at ("0"; another level adds it and the sources of
// every shader under glsl/ to the key).
std::string referenceKey(const scene::Scene& scene, const render::CameraView& camera, int width,
                         int height, int samplesPerPixel, const std::string& glRenderer,
                         const std::string& level = "0");

class ReferenceCache {
public:
    // An empty `dir` disables the cache (every reference is rendered).
    explicit ReferenceCache(std::filesystem::path dir) : dir_(std::move(dir)) {}

    std::filesystem::path pathFor(const std::string& key) const;

    // The cached image for `key`, or `render()`'s, which is written to the cache and read back
    // (so a first and a later run compare against the same half-float values). `wasCached`
    // tells which. Throws InputError when the folder cannot be written.
    image::LinearImage get(const std::string& key, const std::function<image::LinearImage()>& render,
                           bool* wasCached = nullptr);

    std::size_t hits() const { return hits_; }
    std::size_t misses() const { return misses_; }

private:
    std::filesystem::path dir_;
    std::size_t hits_ = 0, misses_ = 0;
};

} // namespace conifer::bench
