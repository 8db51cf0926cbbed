// Replays, in the normal build (no libFuzzer), every saved input of every fuzz target: the
// seed corpus (tests/fuzz/corpus/<target>/) and the reproducers of fixed findings
// (tests/fuzz/regressions/<target>/). Each goes through the same entry function as the
// fuzzer, so a reproducer fails here exactly when the bug it found comes back: an exception
// other than InputError, a broken property (PropertyViolated), or a sanitizer report in the
// asan build. Each input must also finish quickly (the fuzzers run with -timeout=10).
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "fuzz_targets.hpp"

namespace fs = std::filesystem;
using conifer::fuzz::Outcome;
using conifer::fuzz::Target;

namespace {

std::vector<fs::path> filesUnder(const fs::path& dir) {
    std::vector<fs::path> files;
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) return files;
    for (const auto& e : fs::directory_iterator(dir))
        if (e.is_regular_file()) files.push_back(e.path());
    std::sort(files.begin(), files.end());
    return files;
}

std::string readBytes(const fs::path& file) {
    std::ifstream in(file, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

struct Replay {
    int accepted = 0, rejected = 0;
    double slowestSeconds = 0;
    std::string slowest;
};

Replay replayAll(const Target& t, const fs::path& dir) {
    Replay r;
    for (const fs::path& file : filesUnder(dir)) {
        const std::string bytes = readBytes(file);
        SCOPED_TRACE(file.string());
        const auto start = std::chrono::steady_clock::now();
        Outcome outcome = Outcome::Rejected;
        try {
            outcome = t.oneInput(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
        } catch (const std::exception& e) {
            ADD_FAILURE() << file << ": " << typeid(e).name() << ": " << e.what();
            continue;
        }
        const double seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        if (seconds > r.slowestSeconds) r.slowestSeconds = seconds, r.slowest = file.string();
        EXPECT_LT(seconds, 5.0) << file << " is slow: the fuzzers' -timeout is 10 s";
        (outcome == Outcome::Accepted ? r.accepted : r.rejected)++;
    }
    return r;
}

class FuzzReplay : public ::testing::TestWithParam<Target> {};

TEST_P(FuzzReplay, SeedCorpusRunsCleanly) {
    const Target& t = GetParam();
    const Replay r = replayAll(t, fs::path(CONIFER_FUZZ_DIR) / "corpus" / t.name);
    // The seed corpus holds the valid assets as well as the bad-input corpus: a target
    // that rejected everything would not be exploring its parser.
    EXPECT_GT(r.accepted, 0) << t.name << ": no seed input is accepted";
    EXPECT_GT(r.rejected, 0) << t.name << ": no seed input is rejected";
    std::printf("[ corpus ] %s: %d accepted, %d rejected, slowest %.3f s (%s)\n", t.name,
                r.accepted, r.rejected, r.slowestSeconds, r.slowest.c_str());
}

TEST_P(FuzzReplay, RegressionsStayFixed) {
    const Target& t = GetParam();
    const Replay r = replayAll(t, fs::path(CONIFER_FUZZ_DIR) / "regressions" / t.name);
    std::printf("[ regressions ] %s: %d accepted, %d rejected, slowest %.3f s\n", t.name,
                r.accepted, r.rejected, r.slowestSeconds);
}

INSTANTIATE_TEST_SUITE_P(Targets, FuzzReplay, ::testing::ValuesIn(conifer::fuzz::targets()),
                         [](const auto& info) { return std::string(info.param.name); });

} // namespace
