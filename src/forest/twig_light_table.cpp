// The twig level's light table: which needles of an explicit twig the eye sees (see the header).
#include "forest/twig_light_table.hpp"

#include "core/atomic_file.hpp"
#include "core/rng.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <limits>
#include <numbers>
#include <string>
#include <system_error>
#include <thread>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

namespace conifer::forest {

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kGoldenConjugate = 0.6180339887498949; // forest/twig.cpp's turn per cone
// Cones in the sampled stretch: with the golden-ratio turn and a random roll per ray, 32
// cones see the cones' relative turns evenly.
constexpr int kSampledCones = 32;

// Entry parameter of o + t·d into the capped cylinder of radius r around s·axis, s in [0, l]
// (base at the origin of `w = o − base`); false when it misses.
bool needleEntry(const glm::dvec3& w, const glm::dvec3& d, const glm::dvec3& axis, double r, double l,
                 double& tEnter) {
    const double ha = glm::dot(w, axis), da = glm::dot(d, axis);
    const glm::dvec3 wPerp = w - ha * axis, dPerp = d - da * axis;
    const double a2 = glm::dot(dPerp, dPerp), b = glm::dot(wPerp, dPerp);
    const double c = glm::dot(wPerp, wPerp) - r * r;
    double tc0 = -std::numeric_limits<double>::infinity(), tc1 = -tc0;
    if (a2 > 1e-24) {
        const double disc = b * b - a2 * c;
        if (disc < 0) return false;
        const double sq = std::sqrt(disc);
        tc0 = (-b - sq) / a2;
        tc1 = (-b + sq) / a2;
    } else if (c > 0) {
        return false;
    }
    double ts0, ts1;
    if (std::abs(da) < 1e-15) {
        if (ha < 0 || ha > l) return false;
        ts0 = -std::numeric_limits<double>::infinity();
        ts1 = -ts0;
    } else {
        ts0 = -ha / da;
        ts1 = (l - ha) / da;
        if (ts0 > ts1) std::swap(ts0, ts1);
    }
    tEnter = std::max(ts0, tc0);
    return tEnter <= std::min(ts1, tc1);
}


// The cache key of one row: everything its entries depend on.
std::string rowKey(const NeedleParams& np, int row, int hits, int maxRays, std::uint64_t seed) {
    char buf[320];
    std::snprintf(buf, sizeof buf,
                  "conifer twig light row v%d bins %d parts %d views %d spacings %d spacing0 %.17g N %d r/l %.17g "
                  "phi %.17g row %d hits %d maxRays %d seed %llu",
                  kTwigLightTableVersion, kTwigLightBins, kTwigLightParts, kTwigLightViews, kTwigLightSpacings, kTwigLightSpacing0,
                  np.needlesPerCone, np.needleRadiusWorld / np.needleLengthWorld, np.needleAngleRad, row, hits, maxRays,
                  static_cast<unsigned long long>(seed));
    return buf;
}

std::filesystem::path rowFile(const std::filesystem::path& dir, const std::string& key) {
    std::uint64_t h = 1469598103934665603ull; // FNV-1a
    for (unsigned char c : key) h = (h ^ c) * 1099511628211ull;
    char name[48];
    std::snprintf(name, sizeof name, "twig-light-%016llx.bin", static_cast<unsigned long long>(h));
    return dir / name;
}

constexpr std::size_t kRowFloats = static_cast<std::size_t>(kTwigLightViews * kTwigLightStride);

// The row's floats if the file holds exactly this key and size, with finite values.
bool readRow(const std::filesystem::path& file, const std::string& key, float* out) {
    std::ifstream in(file, std::ios::binary);
    if (!in) return false;
    std::uint32_t keySize = 0;
    if (!in.read(reinterpret_cast<char*>(&keySize), sizeof keySize) || keySize != key.size()) return false;
    std::string stored(keySize, '\0');
    if (!in.read(stored.data(), keySize) || stored != key) return false;
    std::uint64_t count = 0;
    if (!in.read(reinterpret_cast<char*>(&count), sizeof count) || count != kRowFloats) return false;
    std::vector<float> row(kRowFloats);
    if (!in.read(reinterpret_cast<char*>(row.data()), static_cast<std::streamsize>(kRowFloats * sizeof(float))))
        return false;
    for (float v : row)
        if (!std::isfinite(v) || v < 0) return false;
    std::copy(row.begin(), row.end(), out);
    return true;
}

void writeRow(const std::filesystem::path& file, const std::string& key, const float* row) {
    writeFileAtomically(file, [&](std::ostream& out) {
        const auto keySize = static_cast<std::uint32_t>(key.size());
        const auto count = static_cast<std::uint64_t>(kRowFloats);
        out.write(reinterpret_cast<const char*>(&keySize), sizeof keySize);
        out.write(key.data(), static_cast<std::streamsize>(key.size()));
        out.write(reinterpret_cast<const char*>(&count), sizeof count);
        out.write(reinterpret_cast<const char*>(row), static_cast<std::streamsize>(kRowFloats * sizeof(float)));
    });
}

} // namespace

std::filesystem::path defaultTwigLightCacheDir() {
    if (const char* env = std::getenv("CONIFER_CACHE_DIR")) {
        const std::string v = env;
        if (v.empty() || v == "off") return {};
        return v;
    }
    if (const char* xdg = std::getenv("XDG_CACHE_HOME"); xdg && *xdg) return std::filesystem::path(xdg) / "conifer";
    if (const char* home = std::getenv("HOME"); home && *home) return std::filesystem::path(home) / ".cache" / "conifer";
    return {};
}

double twigLightViewAngle(int viewIndex) {
    const double t = static_cast<double>(viewIndex) / (kTwigLightViews - 1);
    return kPi * t - std::sin(2 * kPi * t) / 3.0;
}

double twigLightSpacingRow(double dhOverL) {
    const double row = 2.0 * std::log2(std::max(dhOverL, 1e-30) / kTwigLightSpacing0);
    return std::clamp(row, 0.0, double(kTwigLightSpacings - 1));
}

TwigVisibleNeedles twigVisibleNeedles(const NeedleParams& np, double dhOverL, double phiV, int hitTarget,
                                      int maxRays, std::uint64_t seed) {
    const int n = std::max(np.needlesPerCone, 1);
    const double l = np.needleLengthWorld, r = np.needleRadiusWorld;
    const double cphi = std::cos(np.needleAngleRad), sphi = std::sin(np.needleAngleRad);
    const double dh = std::max(dhOverL, 1e-6) * l;
    const double R = l * sphi, boundR = R + 2 * r;
    const double sv = std::max(std::sin(phiV), 1e-6), cv = std::cos(phiV);
    // Cones that a ray through the sampled stretch can meet: its chord spans 2·boundR·|cot φ_V|
    // along the axis, and a needle reaches l·cos φ + r beyond its apex.
    const double chordReach = 2 * boundR * std::abs(cv) / sv;
    const int margin = static_cast<int>(std::min(50000.0, std::ceil((chordReach + l + 2 * r) / dh))) + 1;
    const int kMin = -margin, kMax = kSampledCones + margin;
    // Needle axes per cone (apex at z = k·dh).
    std::vector<glm::dvec3> axes(static_cast<std::size_t>((kMax - kMin + 1) * n));
    std::vector<double> azimuth(axes.size());
    for (int k = kMin; k <= kMax; ++k) {
        const double offset = std::fmod(std::abs(k) * kGoldenConjugate, 1.0) * (k < 0 ? -1.0 : 1.0);
        for (int j = 0; j < n; ++j) {
            const double theta = 2 * kPi * (j + offset) / n;
            const std::size_t i = static_cast<std::size_t>((k - kMin) * n + j);
            axes[i] = glm::dvec3(sphi * std::cos(theta), sphi * std::sin(theta), cphi);
            azimuth[i] = theta;
        }
    }
    const double zLoNeedle = std::min(0.0, l * cphi) - r, zHiNeedle = std::max(0.0, l * cphi) + r;
    const double edge = boundR / R; // sample out to the tips' caps, normalise to 2R
    Rng rng(seed);
    TwigVisibleNeedles out;
    std::array<std::int64_t, kTwigLightCells> count{};
    std::int64_t hits = 0;
    const double far = 4 * boundR / sv + 4 * l;
    constexpr int kBatch = 2000;
    int rays = 0;
    // Whole batches only, so that every batch covers the band evenly.
    for (int i = 0; i < kBatch || (hits < hitTarget && rays < maxRays); ++i) {
        if (i == kBatch) i = 0;
        ++rays;
        const double roll = 2 * kPi * rng.uniform();
        const glm::dvec3 eV(std::cos(roll), std::sin(roll), 0.0);
        const glm::dvec3 eU(-eV.y, eV.x, 0.0); // z × eV
        const glm::dvec3 V = sv * eV + cv * glm::dvec3(0, 0, 1);
        // Stratified across the band, uniform along the stretch.
        const double x = (-1.0 + 2.0 * (i + rng.uniform()) / kBatch) * edge * R;
        const double t = kSampledCones * dh * rng.uniform();
        const glm::dvec3 origin = x * eU + glm::dvec3(0, 0, t) + V * far;
        const glm::dvec3 d = -V;
        // The ray's z-range inside the bounding cylinder (|x| < boundR there).
        const double half = std::sqrt(std::max(boundR * boundR - x * x, 0.0)) / sv;
        const double zA = origin.z + d.z * (far - half), zB = origin.z + d.z * (far + half);
        const int k0 = std::max(kMin, static_cast<int>(std::ceil((std::min(zA, zB) - zHiNeedle) / dh)));
        const int k1 = std::min(kMax, static_cast<int>(std::floor((std::max(zA, zB) - zLoNeedle) / dh)));
        double best = std::numeric_limits<double>::infinity();
        std::size_t bestNeedle = 0;
        // Cones in the ray's order: once a cone's slab of needles starts beyond the closest
        // hit, none further can be closer (near the axis a ray meets hundreds of cones).
        const bool down = d.z < 0;
        for (int step = 0; step <= k1 - k0; ++step) {
            const int k = down ? k1 - step : k0 + step;
            if (std::abs(d.z) > 1e-9) {
                const double slabEnter = down ? (k * dh + zHiNeedle - origin.z) / d.z : (k * dh + zLoNeedle - origin.z) / d.z;
                if (slabEnter > best) break;
            }
            const glm::dvec3 w = origin - glm::dvec3(0, 0, k * dh);
            for (int j = 0; j < n; ++j) {
                const std::size_t idx = static_cast<std::size_t>((k - kMin) * n + j);
                double te;
                if (needleEntry(w, d, axes[idx], r, l, te) && te < best) {
                    best = te;
                    bestNeedle = idx;
                }
            }
        }
        ++out.raysCast;
        if (!std::isfinite(best)) continue;
        ++hits;
        double rel = std::remainder(azimuth[bestNeedle] - roll, 2 * kPi); // [−π, π]
        const int bin =
            std::clamp(static_cast<int>(std::floor((rel + kPi) / (2 * kPi) * kTwigLightBins)), 0, kTwigLightBins - 1);
        // Which part of the needle: the hit's offset from the needle axis against e2 = a × e1.
        const glm::dvec3& a = axes[bestNeedle];
        const glm::dvec3 hit = origin + d * best - glm::dvec3(0, 0, (static_cast<int>(bestNeedle) / n + kMin) * dh);
        const glm::dvec3 radial = hit - glm::dot(hit, a) * a;
        const glm::dvec3 e2 = glm::cross(a, V - glm::dot(V, a) * a);
        int part = 4; // an end cap: the hit is inside the needle's radius
        if (glm::dot(radial, radial) > 0.98 * r * r) {
            const double e2Length = glm::length(e2);
            const double u = e2Length > 1e-12 ? glm::dot(radial, e2) / (r * e2Length) : 0.0;
            part = std::clamp(static_cast<int>(std::floor((u + 1.0) * 2.0)), 0, 3);
        }
        ++count[static_cast<std::size_t>(bin * kTwigLightParts + part)];
    }
    out.opacity = edge * static_cast<double>(hits) / std::max(rays, 1);
    // No mirror averaging (θ → −θ, quarter q → 3 − q): the golden-ratio turn is chiral, and
    // on dense twigs averaging with the mirror image put the specular off by up to 74 %.
    for (int c = 0; c < kTwigLightCells; ++c) {
        // No hit at all: an unhidden needle's quarters at every azimuth.
        out.share[c] = hits > 0 ? static_cast<double>(count[static_cast<std::size_t>(c)]) / static_cast<double>(hits)
                                : (c % kTwigLightParts < 4 ? 0.25 / kTwigLightBins : 0.0);
    }
    return out;
}

TwigLightTable twigLightTable(const NeedleParams& np, double minDhOverL, double maxDhOverL, int hitsPerView,
                              int maxRaysPerView, std::uint64_t seed, int threads,
                              const std::filesystem::path& cacheDir) {
    const auto start = std::chrono::steady_clock::now();
    TwigLightTable table;
    table.entries.assign(static_cast<std::size_t>(kTwigLightSpacings * kTwigLightViews * kTwigLightStride), 0.0f);
    const double lo = std::min(minDhOverL, maxDhOverL), hi = std::max(minDhOverL, maxDhOverL);
    table.firstRow = static_cast<int>(std::floor(twigLightSpacingRow(lo)));
    table.lastRow = std::min(kTwigLightSpacings - 1, static_cast<int>(std::ceil(twigLightSpacingRow(hi))));
    auto at = [&](int row, int view, int k) -> float& {
        return table.entries[static_cast<std::size_t>((row * kTwigLightViews + view) * kTwigLightStride + k)];
    };
    // The (row, view) entries off the axis, shared out among the threads.
    std::vector<std::pair<int, int>> jobs;
    std::vector<int> computed;
    for (int row = table.firstRow; row <= table.lastRow; ++row) {
        if (!cacheDir.empty()) {
            const std::string key = rowKey(np, row, hitsPerView, maxRaysPerView, seed);
            if (readRow(rowFile(cacheDir, key), key, &at(row, 0, 0))) {
                ++table.rowsFromCache;
                continue;
            }
        }
        computed.push_back(row);
        for (int view = 1; view + 1 < kTwigLightViews; ++view) jobs.emplace_back(row, view);
    }
    std::atomic<std::size_t> next{0};
    std::atomic<std::int64_t> rays{0};
    auto work = [&] {
        for (std::size_t i = next++; i < jobs.size(); i = next++) {
            const auto [row, view] = jobs[i];
            const double dhOverL = kTwigLightSpacing0 * std::exp2(0.5 * row);
            const double phiV = twigLightViewAngle(view);
            const TwigVisibleNeedles e = twigVisibleNeedles(np, dhOverL, phiV, hitsPerView, maxRaysPerView,
                                                            seed * 7919 + static_cast<std::uint64_t>(i));
            rays += e.raysCast;
            // The depth of the band's hit fraction, at most that of half a ray missing.
            const double edge = 1.0 + 2.0 * np.needleRadiusWorld / (np.needleLengthWorld * std::sin(np.needleAngleRad));
            const double miss = std::max(1.0 - e.opacity / edge, 0.5 / static_cast<double>(std::max<std::int64_t>(e.raysCast, 1)));
            at(row, view, 0) = static_cast<float>(-std::log(miss) * std::sin(phiV));
            for (int c = 0; c < kTwigLightCells; ++c) at(row, view, 1 + c) = static_cast<float>(e.share[c]);
        }
    };
    int count = threads > 0 ? threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    count = std::max(1, std::min<int>(count, static_cast<int>(jobs.size())));
    std::vector<std::thread> pool;
    for (int t = 1; t < count; ++t) pool.emplace_back(work);
    work();
    for (std::thread& t : pool) t.join();
    // Along the axis every azimuth is seen alike: each bin gets the neighbour's parts averaged
    // over its bins; the depth is the neighbour's.
    for (int row : computed) {
        for (auto [view, neighbour] : {std::pair{0, 1}, {kTwigLightViews - 1, kTwigLightViews - 2}}) {
            at(row, view, 0) = at(row, neighbour, 0);
            for (int k = 0; k < kTwigLightParts; ++k) {
                double sum = 0;
                for (int b = 0; b < kTwigLightBins; ++b) sum += at(row, neighbour, 1 + b * kTwigLightParts + k);
                for (int b = 0; b < kTwigLightBins; ++b)
                    at(row, view, 1 + b * kTwigLightParts + k) = static_cast<float>(sum / kTwigLightBins);
            }
        }
    }
    if (!cacheDir.empty()) {
        for (int row : computed)
            writeRow(rowFile(cacheDir, rowKey(np, row, hitsPerView, maxRaysPerView, seed)),
                     rowKey(np, row, hitsPerView, maxRaysPerView, seed), &at(row, 0, 0));
    }
    // Rows outside the prototype's spacings: the nearest computed row.
    for (int row = 0; row < kTwigLightSpacings; ++row) {
        const int src = std::clamp(row, table.firstRow, table.lastRow);
        if (src == row) continue;
        for (int view = 0; view < kTwigLightViews; ++view)
            for (int k = 0; k < kTwigLightStride; ++k) at(row, view, k) = at(src, view, k);
    }
    table.raysCast = rays;
    table.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return table;
}

} // namespace conifer::forest
