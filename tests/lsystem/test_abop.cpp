// Examples of "The Algorithmic Beauty of Plants" (ABOP) reproduced exactly. CPU only.
#include <gtest/gtest.h>

#include <cmath>

#include "core/error.hpp"
#include "lsystem/derive.hpp"
#include "lsystem/grammar.hpp"

using namespace conifer::lsystem;

namespace {
std::string deriveText(const std::string& text, int steps, std::uint64_t seed = 1) {
    return toString(derive(parseGrammar(text, "test.lsys"), steps, seed));
}
} // namespace

// ABOP §1.2, Figure 1.3: Lindenmayer's algae, a -> ab, b -> a, from b. Upper case here.
TEST(LsystemAbop, AlgaeFirstStepsExact) {
    const std::string g = "axiom: B\nA -> AB\nB -> A\n";
    const char* expected[] = {"B", "A", "AB", "ABA", "ABAAB", "ABAABABA", "ABAABABAABAAB"};
    for (int n = 0; n < 7; ++n) EXPECT_EQ(deriveText(g, n), expected[n]) << "step " << n;
}

// The algae lengths are Fibonacci numbers: |w_n| = F(n+1) with F(1) = F(2) = 1.
TEST(LsystemAbop, AlgaeLengthsAreFibonacci) {
    const Grammar g = parseGrammar("axiom: B\nA -> AB\nB -> A\n", "algae.lsys");
    std::size_t a = 1, b = 1; // F(1), F(2)
    for (int n = 1; n <= 25; ++n) {
        EXPECT_EQ(derive(g, n, 0).size(), b) << "step " << n;
        const std::size_t c = a + b;
        a = b;
        b = c;
    }
}

// ABOP Figure 1.7a, quadratic Koch island: w = F-F-F-F, F -> F-F+F+FF-F-F+F.
// Each rewrite of F makes 8 F and 6 turns: after n steps 4*8^n F and
// 3 + 6*4*(8^n - 1)/7 turns (59 modules at n = 1, 243419 at n = 5).
TEST(LsystemAbop, QuadraticKochIsland) {
    const std::string g = "axiom: F-F-F-F\nF -> F-F+F+FF-F-F+F\n";
    const std::string side = "F-F+F+FF-F-F+F";
    EXPECT_EQ(deriveText(g, 1), side + "-" + side + "-" + side + "-" + side);
    const Grammar grammar = parseGrammar(g, "koch.lsys");
    std::size_t power = 8;
    for (int n = 0; n <= 5; ++n) {
        const ModuleString s = derive(grammar, n, 0);
        const std::size_t f = 4 * power / 8, turns = 3 + 24 * (power / 8 - 1) / 7;
        EXPECT_EQ(s.size(), f + turns) << "step " << n;
        EXPECT_EQ(countModules(s)["F"], f) << "step " << n;
        power *= 8;
    }
}

// ABOP Figure 1.24a, bracketed plant: F -> F[+F]F[-F]F; |w_n| = 5^n + 6 (5^n - 1)/4,
// 7811 modules at n = 5 as in the figure.
TEST(LsystemAbop, BracketedPlantFigure124a) {
    const std::string g = "axiom: F\nF -> F[+F]F[-F]F\n";
    EXPECT_EQ(deriveText(g, 1), "F[+F]F[-F]F");
    EXPECT_EQ(deriveText(g, 2),
              "F[+F]F[-F]F[+F[+F]F[-F]F]F[+F]F[-F]F[-F[+F]F[-F]F]F[+F]F[-F]F");
    const Grammar grammar = parseGrammar(g, "plant.lsys");
    std::size_t p5 = 1;
    for (int n = 0; n <= 5; ++n) {
        EXPECT_EQ(derive(grammar, n, 0).size(), p5 + 6 * (p5 - 1) / 4) << "step " << n;
        p5 *= 5;
    }
    EXPECT_EQ(derive(grammar, 5, 0).size(), 7811u);
}

// ABOP §1.10.1, the parametric example and its derivation (Figure 1.31), step by step.
TEST(LsystemAbop, ParametricFigure131) {
    const std::string g = "w: B(2)A(4,4)\n"
                          "A(x,y) : y <= 3 -> A(x*2, x+y)\n"
                          "A(x,y) : y > 3 -> B(x)A(x/y, 0)\n"
                          "B(x) : x < 1 -> C\n"
                          "B(x) : x >= 1 -> B(x-1)\n";
    EXPECT_EQ(deriveText(g, 0), "B(2)A(4,4)");
    EXPECT_EQ(deriveText(g, 1), "B(1)B(4)A(1,0)");
    EXPECT_EQ(deriveText(g, 2), "B(0)B(3)A(2,1)");
    EXPECT_EQ(deriveText(g, 3), "CB(2)A(4,3)");
    EXPECT_EQ(deriveText(g, 4), "CB(1)A(8,7)");
    const ModuleString s5 = derive(parseGrammar(g, "p.lsys"), 5, 0);
    ASSERT_EQ(s5.size(), 4u);
    EXPECT_EQ(s5[0].symbol, "C");
    EXPECT_EQ(s5[1], (Module{"B", {0}}));
    EXPECT_EQ(s5[2], (Module{"B", {8}}));
    EXPECT_EQ(s5[3].symbol, "A");
    EXPECT_DOUBLE_EQ(s5[3].params[0], 8.0 / 7.0);
}

// ABOP §1.8: a signal propagating along a filament, b < a -> b, b -> a.
TEST(LsystemAbop, ContextSensitiveSignal) {
    const std::string g = "axiom: baaaaaaa\nb < a -> b\nb -> a\n";
    EXPECT_EQ(deriveText(g, 1), "abaaaaaa");
    EXPECT_EQ(deriveText(g, 3), "aaabaaaa");
    EXPECT_EQ(deriveText(g, 7), "aaaaaaab");
}

// Contexts in a bracketed string (ABOP §1.8): the left context is on the path to the
// root, the right context on the same branch past side branches; #ignore symbols skipped.
TEST(LsystemAbop, ContextWithBracketsAndIgnore) {
    EXPECT_EQ(deriveText("#ignore: + -\naxiom: B[+A]-A\nB < A -> B\n", 1), "B[+B]-B");
    EXPECT_EQ(deriveText("axiom: B[+A]-A\nB < A -> B\n", 1), "B[+A]-A"); // '+' '-' not ignored
    EXPECT_EQ(deriveText("axiom: A[C]B\nA > B -> X\n", 1), "X[C]B");
    EXPECT_EQ(deriveText("axiom: A[B]C\nA > B -> X\n", 1), "A[B]C"); // B is in a side branch
    EXPECT_EQ(deriveText("axiom: [A]B\nA > B -> X\n", 1), "[A]B");   // branch ends before B
    // Context parameters are bound too: left, predecessor, right, in that order.
    EXPECT_EQ(deriveText("axiom: P(1)Q(2)R(3)\nP(a) < Q(b) > R(c) -> Q(100*a + 10*b + c)\n", 1),
              "P(1)Q(123)R(3)");
}

// ABOP eq (1.7), the stochastic plant: same seed, same string; other seeds differ.
TEST(LsystemAbop, StochasticIsDeterministicPerSeed) {
    const std::string g = "axiom: F\n"
                          "F -> (0.33) F[+F]F[-F]F\n"
                          "F -> (0.33) F[+F]F\n"
                          "F -> (0.34) F[-F]F\n";
    const Grammar grammar = parseGrammar(g, "stochastic.lsys");
    const std::string a = toString(derive(grammar, 5, 42));
    EXPECT_EQ(a, toString(derive(grammar, 5, 42)));
    int different = 0;
    for (std::uint64_t seed = 1; seed <= 10; ++seed)
        different += toString(derive(grammar, 5, seed)) != a;
    EXPECT_GE(different, 9);
}

// Frequencies of the alternatives over 2^16 independent draws, within 5 sigma of the
// binomial spread (sigma = sqrt(p(1-p)/n) <= 0.002).
TEST(LsystemAbop, StochasticFrequenciesMatchProbabilities) {
    const std::string g = "axiom: R(16)\n"
                          "R(n) : n > 0 -> R(n-1) R(n-1)\n"
                          "R(n) : n == 0 -> (0.2) X\n"
                          "R(n) : n == 0 -> (0.5) Y\n"
                          "R(n) : n == 0 -> (0.3) Z\n";
    const ModuleString s = derive(parseGrammar(g, "freq.lsys"), 17, 7);
    ASSERT_EQ(s.size(), 65536u);
    auto counts = countModules(s);
    const double n = 65536.0;
    const double p[] = {0.2, 0.5, 0.3};
    const char* sym[] = {"X", "Y", "Z"};
    double chi2 = 0.0;
    for (int k = 0; k < 3; ++k) {
        const double freq = counts[sym[k]] / n;
        const double sigma = std::sqrt(p[k] * (1 - p[k]) / n);
        EXPECT_NEAR(freq, p[k], 5 * sigma) << sym[k];
        chi2 += std::pow(counts[sym[k]] - n * p[k], 2) / (n * p[k]);
    }
    // Chi-square with 2 degrees of freedom: P(chi2 > 13.8) = 0.001.
    EXPECT_LT(chi2, 13.8);
}

// toString writes numbers that read back exactly.
TEST(LsystemAbop, ToStringRoundTrips) {
    const ModuleString s = {{"F", {1.5}}, {"+", {30}}, {"[", {}}, {"M1", {0.1, -2e-7}},
                            {"L2", {1.0 / 3.0, 8, 16}}, {"]", {}}, {"A", {}}, {"B12", {}}};
    const std::string text = toString(s);
    EXPECT_EQ(text, "F(1.5)+(30)[M1(0.1,-2e-07)L2(0.3333333333333333,8,16)]AB12");
    EXPECT_EQ(parseModuleString(text, "roundtrip"), s);
}

// Names: one letter and optional digits, so FF is two modules and M1M2 is two.
TEST(LsystemAbop, ModuleNamesSplit) {
    auto c = countModules(parseModuleString("FF M1M2 f(2) D12 + - & ^ \\ / | !", "names"));
    EXPECT_EQ(c["F"], 2u);
    EXPECT_EQ(c["M1"], 1u);
    EXPECT_EQ(c["M2"], 1u);
    EXPECT_EQ(c["f"], 1u);
    EXPECT_EQ(c["D12"], 1u);
    EXPECT_EQ(c.size(), 13u);
}

// A step where no rule applies ends the derivation early: a million steps cost nothing.
TEST(LsystemAbop, FixedPointStopsEarly) {
    const Grammar g = parseGrammar("axiom: A\nA -> B\n", "fix.lsys");
    DeriveLimits limits;
    limits.maxSteps = 1'000'000;
    EXPECT_EQ(toString(derive(g, 1'000'000, 0, limits)), "B");
}

// Overrides replace #define values, and later #defines see them.
TEST(LsystemAbop, OverridesReplaceDefines) {
    const std::string text = "#define N 2\n#define TWICE 2*N\naxiom: A(TWICE)\nsteps: N\n";
    const Grammar g = parseGrammar(text, "o.lsys", {{"N", 5}});
    EXPECT_EQ(g.constant("TWICE"), 10);
    EXPECT_EQ(g.steps, 5);
    EXPECT_EQ(toString(g.axiom()), "A(10)");
    try {
        parseGrammar(text, "o.lsys", {{"NN", 5}});
        FAIL() << "an override of a missing #define must be an error";
    } catch (const conifer::InputError& e) {
        EXPECT_EQ(e.where(), "o.lsys: NN");
    }
}

// ABOP's cut symbol `%`: after each step, a % and the rest of its branch are erased, the
// branch's ']' stays; outside any branch it erases the rest of the string.
TEST(LsystemAbop, CutErasesTheRestOfItsBranch) {
    EXPECT_EQ(deriveText("axiom: F [ + F % F [ - F ] F ] F", 0), "F[+F]F");
    EXPECT_EQ(deriveText("axiom: F % F [ F ] F", 0), "F");
    // Nested branches: the cut reaches out to its own branch's end only.
    EXPECT_EQ(deriveText("axiom: [ F [ F % [ F ] F ] F ] F", 0), "[F[F]F]F");
    // Produced by a rule: the apex A dies after two steps and takes its branch with it,
    // while the branch's base (already drawn) stays; the side branch outside is kept.
    const std::string grammar = "axiom: [ A(0) ] [ F ]\n"
                                "A(t) : t < 2 -> F(1) A(t + 1)\n"
                                "A(t) : t >= 2 -> % F(9)\n";
    EXPECT_EQ(deriveText(grammar, 2), "[F(1)F(1)A(2)][F]");
    EXPECT_EQ(deriveText(grammar, 3), "[F(1)F(1)][F]");
    // A string without % is untouched, so the seed's pines derive as before (tests/lsystem).
    EXPECT_EQ(deriveText("axiom: F [ F ] F", 0), "F[F]F");
}

// `$` is a turtle symbol without parameters: it passes through derivation unchanged.
TEST(LsystemAbop, RollToHorizontalIsAModule) {
    EXPECT_EQ(deriveText("axiom: A\nA -> F $ + F\n", 1), "F$+F");
    auto c = countModules(parseModuleString("F $ % F", "names"));
    EXPECT_EQ(c["$"], 1u);
    EXPECT_EQ(c["%"], 1u);
}
