#include "core/atomic_file.hpp"

#include <chrono>
#include <fstream>
#include <string>
#include <thread>
#include <unistd.h>

namespace conifer {

bool writeFileAtomically(const std::filesystem::path& file, const std::function<void(std::ostream&)>& payload) {
    std::error_code ec;
    if (file.has_parent_path()) std::filesystem::create_directories(file.parent_path(), ec);
    if (ec) return false;
    // Unique per process, thread and moment: concurrent writers of one file never collide.
    const std::size_t writer = std::hash<std::thread::id>{}(std::this_thread::get_id()) ^
                               static_cast<std::size_t>(std::chrono::steady_clock::now().time_since_epoch().count());
    const std::filesystem::path tmp = file.string() + ".tmp" + std::to_string(::getpid()) + "-" + std::to_string(writer);
    {
        std::ofstream out(tmp, std::ios::binary);
        if (!out) return false;
        payload(out);
        out.flush();
        if (!out) {
            out.close();
            std::filesystem::remove(tmp, ec);
            return false;
        }
    }
    std::filesystem::rename(tmp, file, ec);
    if (ec) {
        std::filesystem::remove(tmp, ec);
        return false;
    }
    return true;
}

} // namespace conifer
