#include "core/data_dir.hpp"

#include <cstdlib>

namespace conifer {

namespace fs = std::filesystem;

fs::path findDataDir(const char* envVar, const char* name, const char* marker, const fs::path& sourceDir) {
    if (const char* env = std::getenv(envVar); env && *env) return env;
    std::error_code ec;
    const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
    if (!ec) {
        const fs::path installed = exe.parent_path().parent_path() / "share/conifer" / name;
        if (fs::exists(installed / marker, ec)) return installed;
    }
    return sourceDir;
}

} // namespace conifer
