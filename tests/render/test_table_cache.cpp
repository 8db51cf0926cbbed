// CPU only (no GL): the disk cache of the levels' start-up tables (render/table_cache.hpp).
// A table read back equals the one computed, bit for bit; the key holds every input (a
// changed needle parameter is another file); a file whose stored key differs, or that is
// truncated, is recomputed; prototypes with equal needles share one computation.
#include "render/table_cache.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <unistd.h>

using namespace conifer;

namespace {

forest::NeedleParams someNeedles() {
    forest::NeedleParams p;
    p.needlesPerCone = 6; // few needles: the scanline unions are quick
    p.needleLengthWorld = 0.05;
    p.needleRadiusWorld = 0.001;
    p.needleAngleRad = 0.7;
    return p;
}

std::filesystem::path freshDir() {
    const auto dir = std::filesystem::temp_directory_path() /
                     ("conifer-table-cache-" + std::to_string(::getpid()) + "-" +
                      std::to_string(std::chrono::steady_clock::now().time_since_epoch().count()));
    std::filesystem::remove_all(dir);
    return dir;
}

} // namespace

TEST(TableCacheCpu, KeyHoldsEveryInput) {
    const forest::NeedleParams a = someNeedles();
    forest::NeedleParams b = a;
    b.needleRadiusWorld = std::nextafter(a.needleRadiusWorld, 1.0);
    forest::NeedleParams c = a;
    c.needlesPerCone = 7;
    EXPECT_NE(render::needleTablesKey(a), render::needleTablesKey(b));
    EXPECT_NE(render::needleTablesKey(a), render::needleTablesKey(c));
    EXPECT_EQ(render::needleTablesKey(a), render::needleTablesKey(someNeedles()));
    EXPECT_NE(render::needleTablesKey(a).find("v" + std::to_string(render::kNeedleTablesVersion)), std::string::npos);
}

TEST(TableCacheCpu, DiskRoundTripSharingAndBadFiles) {
    const auto dir = freshDir();
    const forest::NeedleParams np = someNeedles();
    render::NeedleTables computed;
    {
        render::NeedleTableCache cache(dir);
        computed = cache.get(np);
        cache.get(np); // a second prototype with the same needles
        EXPECT_EQ(cache.computed(), 1);
        EXPECT_EQ(cache.memoryHits(), 1);
        EXPECT_EQ(cache.diskHits(), 0);
    }
    // The tables as computed without any cache.
    EXPECT_EQ(computed.coneUnion, render::coneUnionTable(np, 512, 4));
    std::vector<std::filesystem::path> files;
    for (const auto& e : std::filesystem::directory_iterator(dir)) files.push_back(e.path());
    ASSERT_EQ(files.size(), 1u); // no temporary left behind
    {
        render::NeedleTableCache cache(dir);
        const render::NeedleTables& read = cache.get(np);
        EXPECT_EQ(cache.diskHits(), 1);
        EXPECT_EQ(cache.computed(), 0);
        EXPECT_EQ(read.coneUnion, computed.coneUnion);
        EXPECT_EQ(read.twigOverlap, computed.twigOverlap);
    }
    // Truncated: recomputed and rewritten.
    std::filesystem::resize_file(files[0], std::filesystem::file_size(files[0]) - 4);
    {
        render::NeedleTableCache cache(dir);
        EXPECT_EQ(cache.get(np).coneUnion, computed.coneUnion);
        EXPECT_EQ(cache.computed(), 1);
    }
    // Another key in the file (a hash collision, or an edited file): recomputed.
    {
        std::fstream f(files[0], std::ios::in | std::ios::out | std::ios::binary);
        f.seekp(0);
        f.put('X');
    }
    {
        render::NeedleTableCache cache(dir);
        EXPECT_EQ(cache.get(np).twigOverlap, computed.twigOverlap);
        EXPECT_EQ(cache.computed(), 1);
        EXPECT_EQ(cache.diskHits(), 0);
    }
    // No folder: computed every time, no error.
    render::NeedleTableCache none({});
    EXPECT_EQ(none.get(np).coneUnion, computed.coneUnion);
    EXPECT_EQ(none.computed(), 1);
    std::filesystem::remove_all(dir);
}

// Level 1's strip overlap table (render::stripOverlapTable) in the same cache: computed once,
// read back bit for bit, another file per twig (cone count, spacing), a truncated file
// recomputed.
TEST(TableCacheCpu, StripOverlapRoundTrip) {
    const auto dir = freshDir();
    const forest::NeedleParams np = someNeedles();
    render::StripOverlapTable computed{};
    {
        render::NeedleTableCache cache(dir);
        computed = cache.stripOverlap(np, 4, 0.01);
        cache.stripOverlap(np, 4, 0.01);
        EXPECT_EQ(cache.computed(), 1);
        EXPECT_EQ(cache.memoryHits(), 1);
        cache.stripOverlap(np, 4, 0.02); // another spacing: another table
        EXPECT_EQ(cache.computed(), 2);
    }
    EXPECT_EQ(computed, render::stripOverlapTable(np, 4, 0.01));
    std::vector<std::filesystem::path> files;
    for (const auto& e : std::filesystem::directory_iterator(dir)) files.push_back(e.path());
    ASSERT_EQ(files.size(), 2u);
    {
        render::NeedleTableCache cache(dir);
        EXPECT_EQ(cache.stripOverlap(np, 4, 0.01), computed);
        EXPECT_EQ(cache.diskHits(), 1);
        EXPECT_EQ(cache.computed(), 0);
    }
    for (const auto& f : files) std::filesystem::resize_file(f, std::filesystem::file_size(f) - 4);
    {
        render::NeedleTableCache cache(dir);
        EXPECT_EQ(cache.stripOverlap(np, 4, 0.01), computed);
        EXPECT_EQ(cache.computed(), 1);
    }
    std::filesystem::remove_all(dir);
}
