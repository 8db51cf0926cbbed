// Bounded growth: module limit, parameter limit, bracket depth, step count. CPU only.
#include <gtest/gtest.h>

#include <chrono>
#include <sys/resource.h>

#include "core/error.hpp"
#include "lsystem/derive.hpp"
#include "lsystem/grammar.hpp"

using namespace conifer::lsystem;

namespace {
long peakRssKiB() {
    rusage u{};
    getrusage(RUSAGE_SELF, &u);
    return u.ru_maxrss;
}
} // namespace

// A -> 10 A grows tenfold per step: step 7 would make 10^7 modules, over the default
// 5 000 000. It must stop there, quickly, without ever holding 10^7 modules.
TEST(LsystemLimits, ExplodingGrammarStopsAtModuleLimit) {
    const Grammar g = parseGrammar("axiom: A\nA -> AAAAAAAAAA\n", "explode.lsys");
    const long rssBefore = peakRssKiB();
    const auto t0 = std::chrono::steady_clock::now();
    try {
        derive(g, 50, 0);
        FAIL() << "no limit error";
    } catch (const conifer::InputError& e) {
        EXPECT_EQ(e.where(), "explode.lsys");
        EXPECT_NE(e.reason().find("derivation step 7 makes more than 5000000 modules"),
                  std::string::npos)
            << e.reason();
    }
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_LT(seconds, 5.0);
    // Two compact strings of at most 5e6 modules (4 + 4 bytes each) and their growth: the
    // peak must stay far below what 10^7 ModuleString entries would take (~900 MB).
    EXPECT_LT(peakRssKiB() - rssBefore, 200 * 1024) << "KiB of peak growth";
}

TEST(LsystemLimits, ConfigurableModuleLimit) {
    const Grammar g = parseGrammar("axiom: A\nA -> AA\n", "double.lsys");
    DeriveLimits limits;
    limits.maxModules = 1024;
    EXPECT_EQ(derive(g, 10, 0, limits).size(), 1024u); // exactly at the limit is fine
    try {
        derive(g, 11, 0, limits);
        FAIL();
    } catch (const conifer::InputError& e) {
        EXPECT_NE(e.reason().find("step 11 makes more than 1024 modules"), std::string::npos)
            << e.reason();
    }
}

TEST(LsystemLimits, ParameterLimit) {
    const Grammar g = parseGrammar("axiom: A(1,2,3,4)\nA(a,b,c,d) -> A(a,b,c,d)A(a,b,c,d)\n",
                                   "params.lsys");
    DeriveLimits limits;
    limits.maxParameters = 4 * 256;
    EXPECT_EQ(derive(g, 8, 0, limits).size(), 256u);
    EXPECT_THROW(derive(g, 9, 0, limits), conifer::InputError);
}

// A -> [A] nests one level deeper per step; the limit names the depth and the step.
TEST(LsystemLimits, BracketDepthLimit) {
    const Grammar g = parseGrammar("axiom: A\nA -> F[A]\n", "deep.lsys");
    DeriveLimits limits;
    limits.maxDepth = 100;
    EXPECT_EQ(derive(g, 100, 0, limits).size(), 100u * 3 + 1);
    try {
        derive(g, 101, 0, limits);
        FAIL();
    } catch (const conifer::InputError& e) {
        EXPECT_EQ(e.where(), "deep.lsys");
        EXPECT_NE(e.reason().find("step 101 nests brackets 101 deep, over the depth limit of 100"),
                  std::string::npos)
            << e.reason();
    }
    // The default depth limit (1024) holds too.
    EXPECT_THROW(derive(g, 2000, 0), conifer::InputError);
}

TEST(LsystemLimits, StepLimit) {
    const Grammar g = parseGrammar("axiom: A\nA -> A\n", "steps.lsys");
    DeriveLimits limits;
    limits.maxSteps = 50;
    EXPECT_NO_THROW(derive(g, 50, 0, limits));
    EXPECT_THROW(derive(g, 51, 0, limits), conifer::InputError);
}
