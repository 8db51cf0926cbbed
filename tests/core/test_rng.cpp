// The portable RNG: a fixed sequence on every machine, uniform, unbiased bounds. CPU only.
#include "core/rng.hpp"

#include <cmath>
#include <gtest/gtest.h>
#include <vector>

using conifer::Rng;

TEST(RngCpu, SequenceIsFixedForASeed) {
    // Golden values: any change to the generator changes every relief and forest.
    Rng a(42), b(42), c(43);
    std::vector<std::uint32_t> first;
    for (int i = 0; i < 4; ++i) first.push_back(a.nextU32());
    for (int i = 0; i < 4; ++i) EXPECT_EQ(b.nextU32(), first[i]);
    bool differs = false;
    for (int i = 0; i < 4; ++i) differs |= c.nextU32() != first[i];
    EXPECT_TRUE(differs);
    // Constants recorded once on x86-64 (gcc 12): the generator is integer-only, so they
    // hold on any machine and compiler.
    Rng g(1);
    for (std::uint32_t e : {3263537591u, 2277462067u, 93072174u}) EXPECT_EQ(g.nextU32(), e);
    EXPECT_EQ(Rng(123456789, 5).uniform(), 0.18554594965130178);
}

TEST(RngCpu, UniformIsInUnitIntervalAndUniform) {
    Rng r(7);
    constexpr int bins = 20, n = 200000;
    int count[bins] = {};
    for (int i = 0; i < n; ++i) {
        const double u = r.uniform();
        ASSERT_GE(u, 0.0);
        ASSERT_LT(u, 1.0);
        ++count[static_cast<int>(u * bins)];
    }
    double chi2 = 0;
    for (int c : count) chi2 += (c - n / bins) * (c - n / bins) / double(n / bins);
    EXPECT_LT(chi2, 43.8) << "chi-square, 19 dof, p = 0.001";
}

TEST(RngCpu, BelowIsUnbiased) {
    Rng r(9);
    constexpr std::uint32_t bound = 3;
    int count[bound] = {};
    for (int i = 0; i < 300000; ++i) {
        const auto v = r.below(bound);
        ASSERT_LT(v, bound);
        ++count[v];
    }
    for (int c : count) EXPECT_NEAR(c, 100000, 1500);
    EXPECT_EQ(r.below(0), 0u);
}

TEST(RngCpu, MixSeedSeparatesStreams) {
    EXPECT_NE(conifer::mixSeed(1, 0), conifer::mixSeed(1, 1));
    EXPECT_NE(conifer::mixSeed(1, 0), conifer::mixSeed(2, 0));
    EXPECT_EQ(conifer::mixSeed(5, 3), conifer::mixSeed(5, 3));
}
