// Findings of the fuzzing campaign that need the default (large) limits to show, so that a
// saved input of the fuzzers, which run with small limits, would not catch them coming back.
// Each test names the finding of docs/robustness.md it guards.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>

#include "lsystem/derive.hpp"
#include "lsystem/grammar.hpp"

using namespace conifer::lsystem;

namespace {

double secondsToDerive(const std::string& text, int steps, std::size_t* modules) {
    const Grammar g = parseGrammar(text, "context.lsys");
    const auto start = std::chrono::steady_clock::now();
    *modules = derive(g, steps, 1).size();
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

} // namespace

// Finding 1: context matching walked over every skipped module for every module of the
// string, so a step was quadratic. B doubles at each step and is #ignore'd, and the context
// rule listed first never matches but made each B scan all the B before (or after) it:
// 2^16 modules took 4 s, 2^21 (well under the default limit of 5M) hours. Now one look-up
// per context module. The test compares 2^15 with 2^19 modules, so that it holds in any
// build type (RelWithDebInfo: 2^20 in 0.2 s; ASan -O0 about 25 times slower): 16 times the
// modules must cost well under the 256 times of a quadratic step.
void expectLinear(const std::string& grammar) {
    std::size_t small = 0, large = 0;
    const double tSmall = secondsToDerive(grammar, 15, &small);
    const double tLarge = secondsToDerive(grammar, 19, &large);
    EXPECT_EQ(small, 1u << 15);
    EXPECT_EQ(large, 1u << 19);
    EXPECT_LT(tLarge, 60.0);
    // A floor on the small time keeps timer noise from inflating the ratio.
    EXPECT_LT(tLarge / std::max(tSmall, 1e-3), 80.0)
        << "2^15 modules: " << tSmall << " s, 2^19: " << tLarge << " s: quadratic again?";
}

TEST(FuzzFindings, LeftContextOverIgnoredModulesIsLinear) {
    expectLinear("#ignore: B\naxiom: B\nA < B -> B\nB -> BB\n");
}

TEST(FuzzFindings, RightContextOverIgnoredModulesIsLinear) {
    expectLinear("#ignore: B\naxiom: B\nB > A -> B\nB -> BB\n");
}

// The look-up tables must keep ABOP §1.8's meaning: the left context is found across
// ignored modules and whole side branches, the right context across side branches but not
// out of the branch.
TEST(FuzzFindings, ContextLookupsSkipWhatTheWalkSkipped) {
    const Grammar g = parseGrammar("#ignore: I\n"
                                   "axiom: A I [ B I ] I X [ C ] I Y [ D ] Z\n"
                                   "A < X > Y -> P\n" // across I, [ B I ] on the left, [ C ] on the right
                                   "X < Y -> R\n"     // across I and [ C ]
                                   "B > Y -> Q\n"     // never: B's branch ends first
                                   "C > I -> U\n"     // never: likewise
                                   "D < Z -> S\n"     // never: [ D ] is a side branch, Y precedes Z
                                   "Y < Z -> T\n",
                                   "ctx.lsys");
    EXPECT_EQ(toString(derive(g, 1, 1)), "AI[BI]IP[C]IR[D]T");
}
