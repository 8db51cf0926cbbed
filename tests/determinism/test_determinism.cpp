// Determinism on the CPU side: a stochastic grammar's derived string and a forest's placement
// are compared with hashes committed here, computed once. They prove "the same on any x86-64
// machine" only because nothing platform-dependent feeds them; the tests below check the
// inputs that could make them so (see docs/robustness.md, Determinism):
//   - randomness comes from conifer::Rng only (PCG32, integer arithmetic; no std::
//     distribution, whose output differs between standard libraries);
//   - the arithmetic is + - * / sqrt, floor, ceil, min, max and comparisons, which IEEE 754
//     rounds exactly the same everywhere; no libm function (sin, cos, exp, log, pow), whose
//     last bit may differ between libm versions, decides a branch or a value that is hashed,
//     except the one cos() of the slope limit, checked against its correctly rounded value;
//   - no unordered container is iterated (src/ has none: grep unordered_).
// FMA contraction could change the last bit of a*b+c; the default x86-64 target has no FMA
// instructions, so a build with -march=native may legitimately differ.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <numbers>
#include <regex>

#include "forest/placement.hpp"
#include "lsystem/derive.hpp"
#include "lsystem/grammar.hpp"
#include "terrain/fractal_terrain.hpp"

using namespace conifer;

namespace {

// FNV-1a 64, fed with the exact bytes of each value.
class Fnv1a {
public:
    void bytes(const void* p, std::size_t n) {
        const auto* c = static_cast<const unsigned char*>(p);
        for (std::size_t i = 0; i < n; ++i) h_ = (h_ ^ c[i]) * 0x100000001B3ull;
    }
    void f32(float v) {
        std::uint32_t b;
        std::memcpy(&b, &v, 4);
        bytes(&b, 4);
    }
    void u32(std::uint32_t v) { bytes(&v, 4); }
    std::uint64_t value() const { return h_; }

private:
    std::uint64_t h_ = 0xCBF29CE484222325ull;
};

const std::string kGrammarDir = CONIFER_TEST_GRAMMAR_DIR;

std::string readFile(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::uint64_t derivedHash(std::uint64_t seed) {
    const lsystem::Grammar g = lsystem::loadGrammar(kGrammarDir + "/complex_pine.lsys");
    const std::string text = lsystem::toString(lsystem::derive(g, -1, seed));
    Fnv1a h;
    h.bytes(text.data(), text.size());
    return h.value();
}

struct PlacedForest {
    std::uint64_t terrainHash = 0, instancesHash = 0;
    std::size_t instances = 0;
};

PlacedForest placeTestForest(std::uint64_t seed) {
    terrain::TerrainParams tp;
    tp.mountains = 4;
    tp.subdivisions = 8;
    tp.extentWorld = 400;
    tp.heightWorld = 60;
    tp.seed = 5;
    const terrain::FractalTerrain relief(tp);

    forest::ForestSpec spec;
    spec.count = 300;
    spec.minSpacingWorld = 5;
    spec.maxSlopeDeg = 35;
    spec.minScale = 0.8;
    spec.maxScale = 1.2;
    spec.colourVariation = 0.1;
    spec.prototypeWeights = {1, 2};
    forest::TerrainQuery query;
    query.extentWorld = tp.extentWorld;
    query.height = [&relief](float x, float z) { return relief.height(x, z); };
    query.normal = [&relief](float x, float z) { return relief.normal(x, z); };
    const std::vector<forest::TreeInstance> trees = forest::placeForest(spec, query, seed);

    PlacedForest out;
    Fnv1a th;
    for (const glm::vec3& p : relief.mesh().positions) th.f32(p.x), th.f32(p.y), th.f32(p.z);
    for (std::uint32_t i : relief.mesh().indices) th.u32(i);
    out.terrainHash = th.value();
    Fnv1a ih;
    for (const forest::TreeInstance& t : trees) {
        ih.f32(t.position.x), ih.f32(t.position.y), ih.f32(t.position.z);
        ih.f32(t.rotationY), ih.f32(t.scale), ih.u32(t.prototype);
        ih.f32(t.tint.r), ih.f32(t.tint.g), ih.f32(t.tint.b);
    }
    out.instancesHash = ih.value();
    out.instances = trees.size();
    return out;
}

} // namespace

// The complex pine is stochastic (its D rule has two alternatives of probability 0.5).
TEST(DeterminismCpu, StochasticPineDerivationMatchesCommittedHash) {
    EXPECT_EQ(derivedHash(7), 0xb7984a44ae7b6995ull) << std::hex << derivedHash(7);
    // The seed matters: another seed gives another string.
    EXPECT_NE(derivedHash(7), derivedHash(8));
}

// What the hash above relies on: the grammar's expressions call no libm function. The
// #define values are evaluated while parsing, so the file's text is checked as well as the
// compiled successor parameters and conditions.
TEST(DeterminismCpu, PineGrammarUsesNoLibmFunction) {
    const std::string text = readFile(kGrammarDir + "/complex_pine.lsys");
    std::string code; // the text without comments
    for (std::size_t i = 0; i < text.size(); ++i) {
        if (text[i] == '#' && !(i + 1 < text.size() && std::isalpha(static_cast<unsigned char>(text[i + 1])))) {
            while (i < text.size() && text[i] != '\n') ++i;
        }
        if (i < text.size()) code += text[i];
    }
    EXPECT_FALSE(std::regex_search(code, std::regex(R"(\b(sin|cos|tan|exp|log)\s*\(|\^)")))
        << "complex_pine.lsys uses a libm function: its derivation hash may differ between libms";
    const lsystem::Grammar g = lsystem::loadGrammar(kGrammarDir + "/complex_pine.lsys");
    using Op = lsystem::Expression::Op;
    auto checkExpression = [](const lsystem::Expression& e) {
        for (const auto& instr : e.code())
            EXPECT_TRUE(instr.op != Op::Sin && instr.op != Op::Cos && instr.op != Op::Tan &&
                        instr.op != Op::Exp && instr.op != Op::Log && instr.op != Op::Pow);
    };
    for (const lsystem::Production& p : g.productions) {
        if (p.condition) checkExpression(*p.condition);
        for (const lsystem::Successor& s : p.successors)
            for (const lsystem::SuccessorModule& m : s.modules)
                for (const lsystem::Expression& e : m.params) checkExpression(e);
    }
    EXPECT_TRUE(std::any_of(g.productions.begin(), g.productions.end(),
                            [](const lsystem::Production& p) { return p.stochastic; }))
        << "the test needs a stochastic grammar";
}

TEST(DeterminismCpu, TerrainAndPlacementMatchCommittedHashes) {
    const PlacedForest f = placeTestForest(9);
    EXPECT_EQ(f.instances, 300u);
    EXPECT_EQ(f.terrainHash, 0x94a5f110ecd5ec87ull) << std::hex << f.terrainHash;
    EXPECT_EQ(f.instancesHash, 0x14162264a380bcf5ull) << std::hex << f.instancesHash;
    EXPECT_NE(placeTestForest(10).instancesHash, f.instancesHash);
}

// The one libm value that feeds a branch of placement: the slope test compares n.y/|n| with
// cos(maxSlope). 0x1.a367e59158747p-1 is cos(35 pi / 180) correctly rounded (mpmath, 200
// bits); a libm that returned a neighbouring double could flip a tree on the limit.
TEST(DeterminismCpu, SlopeLimitCosineIsCorrectlyRounded) {
    const double x = 35 * std::numbers::pi / 180.0;
    EXPECT_EQ(x, 0x1.38c35418a5bf6p-1);
    EXPECT_EQ(std::cos(x), 0x1.a367e59158747p-1);
}
