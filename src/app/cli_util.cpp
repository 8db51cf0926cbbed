#include "app/cli_util.hpp"

#include <chrono>
#include <cstdio>
#include <sstream>
#include <unistd.h>

namespace conifer::app {

glm::vec3 parseVec3(const std::string& option, const std::string& text) {
    glm::vec3 v;
    std::istringstream in(text);
    std::string part;
    int i = 0;
    while (std::getline(in, part, ',')) {
        if (i >= 3) throw InputError(option, "expected x,y,z (3 numbers), got '" + text + "'");
        try {
            size_t used = 0;
            v[i] = std::stof(part, &used);
            if (used != part.size()) throw std::invalid_argument(part);
        } catch (const std::exception&) {
            throw InputError(option, "'" + part + "' is not a number (in '" + text + "')");
        }
        if (!std::isfinite(v[i]) || std::abs(v[i]) > 1e7f) throw InputError(option, "values must be finite and within 1e7, got '" + text + "'");
        ++i;
    }
    if (i != 3) throw InputError(option, "expected x,y,z (3 numbers), got '" + text + "'");
    return v;
}

std::pair<int, int> parseSize(const std::string& option, const std::string& text) {
    const auto x = text.find('x');
    auto number = [&](const std::string& s) {
        if (s.empty() || s.size() > 6 || s.find_first_not_of("0123456789") != std::string::npos)
            throw InputError(option, "expected WxH (e.g. 960x540), got '" + text + "'");
        return std::stoi(s);
    };
    if (x == std::string::npos) throw InputError(option, "expected WxH (e.g. 960x540), got '" + text + "'");
    const int w = number(text.substr(0, x)), h = number(text.substr(x + 1));
    if (w < 1 || h < 1 || w > 16384 || h > 16384)
        throw InputError(option, "image size " + text + " outside 1x1 .. 16384x16384");
    return {w, h};
}

namespace {
double nowSeconds() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
} // namespace

ProgressBar::ProgressBar(std::string label)
    : label_(std::move(label)), start_(nowSeconds()), terminal_(::isatty(STDERR_FILENO) == 1) {}

ProgressBar::~ProgressBar() {
    if (shown_) std::fprintf(stderr, "\n");
}

void ProgressBar::update(int done, int total) {
    const double elapsed = nowSeconds() - start_;
    if (!terminal_ || (elapsed < 1.0 && done < total) || total <= 0) return;
    shown_ = true;
    constexpr int width = 30;
    const int filled = width * done / total;
    const double eta = done > 0 ? elapsed * (total - done) / done : 0;
    std::fprintf(stderr, "\r%s [%.*s%*s] %d/%d  %.1fs left ", label_.c_str(), filled,
                 "##############################", width - filled, "", done, total, eta);
    std::fflush(stderr);
}

} // namespace conifer::app
