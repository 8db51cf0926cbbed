// The paper's two pines (seed §3, Figure 5): module counts against seed §5.1's totals,
// and the shape (whorls, conical crown) through a small 3D turtle (ABOP §1.5). CPU only.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>

#include "lsystem/derive.hpp"
#include "lsystem/grammar.hpp"

using namespace conifer::lsystem;

namespace {

const std::string kGrammars = std::string(CONIFER_SOURCE_DIR) + "/assets/grammars/";

struct Totals {
    std::size_t branches = 0, cones = 0, needles = 0;
};

// Seed §5.1: branches total = secondary x 2, cones = cones per branch x branches total,
// needles = needles per cone x cones; here read off the derived L1/L2 modules.
Totals countTotals(const ModuleString& s) {
    Totals t;
    for (const Module& m : s) {
        if (m.symbol != "L1" && m.symbol != "L2") continue;
        ++t.branches;
        t.cones += static_cast<std::size_t>(m.params.at(0));
        t.needles += static_cast<std::size_t>(m.params.at(0) * m.params.at(1));
    }
    return t;
}

void expectOnlyTerminals(const ModuleString& s) {
    for (const char* nonTerminal : {"B", "C", "D", "D1", "D2"})
        EXPECT_EQ(countModules(s).count(nonTerminal), 0u) << nonTerminal << " left over";
}

} // namespace

TEST(LsystemPines, SimplePineCountsMatchSeedTable) {
    // Seed §5.1, case (1): 16 branches x 8 cones x 16 or 20 needles, and 24 branches.
    // The seed's row (c) prints 3840 needles for 24 x 8 x 16, which is 3072: its own
    // four-tree table (case 2c: 4 x 3072 = 12288) agrees with 3072, so 3840 is a typo.
    struct Row {
        double branches, needles;
        std::size_t totalBranches, totalNeedles;
    } rows[] = {{8, 16, 16, 2048}, {8, 20, 16, 2560}, {12, 16, 24, 3072}, {12, 20, 24, 3840}};
    for (const Row& r : rows) {
        const Grammar g = loadGrammar(kGrammars + "simple_pine.lsys",
                                      {{"BRANCHES", r.branches}, {"NEEDLES", r.needles}});
        const ModuleString s = derive(g, -1, 1);
        expectOnlyTerminals(s);
        const Totals t = countTotals(s);
        EXPECT_EQ(t.branches, r.totalBranches);
        EXPECT_EQ(t.cones, 8 * r.totalBranches);
        EXPECT_EQ(t.needles, r.totalNeedles);
        auto c = countModules(s);
        EXPECT_EQ(c["M1"], r.totalBranches / 2);
        EXPECT_EQ(c["M2"], r.totalBranches / 2);
        EXPECT_EQ(c["L1"], c["M1"]);
        EXPECT_EQ(c["L2"], c["M2"]);
        EXPECT_EQ(c["N"], 1 + g.constant("WHORLS"));
    }
}

TEST(LsystemPines, ComplexPineCounts) {
    for (double sub : {0.0, 1.0, 2.0}) {
        for (double branches : {8.0, 12.0}) {
            const Grammar g = loadGrammar(kGrammars + "complex_pine.lsys",
                                          {{"BRANCHES", branches}, {"SUB", sub}});
            for (std::uint64_t seed : {1u, 2u}) {
                const ModuleString s = derive(g, -1, seed);
                expectOnlyTerminals(s);
                const std::size_t pairs = static_cast<std::size_t>(branches * (1 + 2 * sub));
                const Totals t = countTotals(s);
                EXPECT_EQ(t.branches, 2 * pairs) << "SUB=" << sub << " BRANCHES=" << branches;
                EXPECT_EQ(t.cones, 8 * 2 * pairs);
                EXPECT_EQ(t.needles, 16 * 8 * 2 * pairs);
                auto c = countModules(s);
                const auto order2 = static_cast<std::size_t>(branches * 2 * sub);
                EXPECT_EQ(c["M3"], order2);
                EXPECT_EQ(c["M4"], order2);
                EXPECT_EQ(c["M1"], static_cast<std::size_t>(branches * (sub + 1)));
            }
        }
    }
    // Defaults: 8 x 3 pairs = 48 branches x 8 cones x 16 needles.
    EXPECT_EQ(countTotals(derive(loadGrammar(kGrammars + "complex_pine.lsys"), -1, 3)).needles,
              6144u);
}

namespace {

using Vec = std::array<double, 3>;
Vec add(Vec a, Vec b, double s = 1) { return {a[0] + s * b[0], a[1] + s * b[1], a[2] + s * b[2]}; }
Vec cross(Vec a, Vec b) {
    return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
double dot(Vec a, Vec b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
// Rodrigues: v turned by `degrees` about the unit axis k.
Vec rotate(Vec v, Vec k, double degrees) {
    const double t = degrees * 3.14159265358979323846 / 180, c = std::cos(t), s = std::sin(t);
    return add(add(Vec{v[0] * c, v[1] * c, v[2] * c}, cross(k, v), s), k, dot(k, v) * (1 - c));
}

struct Turtle {
    Vec pos{0, 0, 0}, h{0, 0, 1}, l{1, 0, 0}, u{0, 1, 0}; // heading up; H x L = U
    int depth = 0;
};

struct BranchTip {
    double whorlZ;  // height of the trunk where the branch starts
    Vec tip;        // end of its last order-1 segment
    Vec direction;  // heading of its first segment
};

// Interprets the pine string as ABOP §1.5 does; collects order-1 branch tips.
std::vector<BranchTip> orderOneTips(const ModuleString& s) {
    std::vector<Turtle> stack;
    Turtle t;
    double trunkZ = 0;
    std::vector<BranchTip> tips;
    for (const Module& m : s) {
        const double a = m.params.empty() ? 0 : m.params[0];
        if (m.symbol == "[") stack.push_back(t);
        else if (m.symbol == "]") { t = stack.back(); stack.pop_back(); }
        else if (m.symbol == "+") { t.h = rotate(t.h, t.u, a); t.l = rotate(t.l, t.u, a); }
        else if (m.symbol == "-") { t.h = rotate(t.h, t.u, -a); t.l = rotate(t.l, t.u, -a); }
        else if (m.symbol == "&") { t.h = rotate(t.h, t.l, a); t.u = rotate(t.u, t.l, a); }
        else if (m.symbol == "^") { t.h = rotate(t.h, t.l, -a); t.u = rotate(t.u, t.l, -a); }
        else if (m.symbol == "\\") { t.l = rotate(t.l, t.h, a); t.u = rotate(t.u, t.h, a); }
        else if (m.symbol == "/") { t.l = rotate(t.l, t.h, -a); t.u = rotate(t.u, t.h, -a); }
        else if (m.symbol == "N") { t.pos = add(t.pos, t.h, a); trunkZ = t.pos[2]; }
        else if (m.symbol == "M1" || m.symbol == "M2") {
            const bool first = tips.empty() || tips.back().whorlZ != trunkZ ||
                               std::hypot(tips.back().tip[0] - t.pos[0],
                                          tips.back().tip[1] - t.pos[1]) > 1e-9;
            t.pos = add(t.pos, t.h, a);
            if (first) tips.push_back({trunkZ, t.pos, t.h});
            else tips.back().tip = t.pos; // the next segment of the same branch
        } else if (m.symbol == "M3" || m.symbol == "M4" || m.symbol == "f") {
            t.pos = add(t.pos, t.h, a);
        }
    }
    return tips;
}

void checkPineShape(const std::string& file, std::size_t expectedTips) {
    const Grammar g = loadGrammar(kGrammars + file);
    const double height = g.constant("HEIGHT");
    const auto tips = orderOneTips(derive(g, -1, 5));
    ASSERT_EQ(tips.size(), expectedTips) << file;
    // Whorls: tips grouped by the trunk height they start from.
    std::map<double, std::vector<BranchTip>> whorls;
    for (const auto& tip : tips) whorls[tip.whorlZ].push_back(tip);
    EXPECT_EQ(whorls.size(), static_cast<std::size_t>(g.constant("WHORLS"))) << file;
    double previousRadius = 1e300;
    for (const auto& [z, branches] : whorls) {
        // Even spacing around the trunk: 2*PAIRS branches, 360/(2*PAIRS) degrees apart.
        std::vector<double> azimuths;
        double radius = 0;
        for (const auto& b : branches) {
            azimuths.push_back(std::atan2(b.direction[1], b.direction[0]) * 180 /
                               3.14159265358979323846);
            radius = std::max(radius, std::hypot(b.tip[0], b.tip[1]));
            EXPECT_LT(b.direction[2], 0.6) << "branches leave the trunk nearly sideways";
            EXPECT_LT(b.tip[2], height) << "no branch above the top";
        }
        std::sort(azimuths.begin(), azimuths.end());
        const double step = 360.0 / azimuths.size();
        for (std::size_t i = 0; i < azimuths.size(); ++i) {
            const double next = i + 1 < azimuths.size() ? azimuths[i + 1] : azimuths[0] + 360;
            EXPECT_NEAR(next - azimuths[i], step, 1e-6) << file << " whorl at z=" << z;
        }
        // Conical crown: the crown radius at a whorl falls with height, and stays within
        // the cone of half-angle atan(SPREAD) whose apex is the top of the tree.
        EXPECT_LT(radius, previousRadius) << file << " whorl at z=" << z;
        EXPECT_LE(radius, g.constant("SPREAD") * (height - z) + 1e-9) << file;
        EXPECT_GE(radius, 0.7 * g.constant("SPREAD") * (height - z)) << file;
        previousRadius = radius;
    }
}

} // namespace

TEST(LsystemPines, SimplePineIsAConicalCrownOfWhorls) { checkPineShape("simple_pine.lsys", 16); }
TEST(LsystemPines, ComplexPineIsAConicalCrownOfWhorls) { checkPineShape("complex_pine.lsys", 16); }
