#pragma once
// The start-up caches' one way of writing a file (render/table_cache, sky_occlusion,
// tree_volume_cache, forest/twig_light_table): the bytes go to a temporary name of this writer's
// own and are renamed over `file`, so a reader sees the old file or the whole new one, never a
// truncated one, and two processes filling one cache never share a file. Creates the folder.
// A failure (no folder, disk full) leaves no file and is not an error: a cache is an optimisation.
#include <filesystem>
#include <functional>
#include <ostream>

namespace conifer {

// `payload` writes the file's bytes to the stream; returns whether `file` now holds them.
bool writeFileAtomically(const std::filesystem::path& file, const std::function<void(std::ostream&)>& payload);

} // namespace conifer
