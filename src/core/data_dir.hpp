#pragma once
// Where the program's data (glsl/, assets/) lives: $ENV_VAR if set, else the installed
// <prefix>/share/conifer/<name> next to the running binary (when it holds `marker`), else the
// source tree the binary was built from.
#include <filesystem>

namespace conifer {

std::filesystem::path findDataDir(const char* envVar, const char* name, const char* marker,
                                  const std::filesystem::path& sourceDir);

} // namespace conifer
