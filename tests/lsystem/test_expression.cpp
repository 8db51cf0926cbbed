// Expression evaluation: fixed cases, then random expressions printed with the fewest
// parentheses their precedence needs, parsed, and compared with a direct evaluation of
// the same tree in C++. CPU only.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "core/error.hpp"
#include "core/rng.hpp"
#include "lsystem/derive.hpp"
#include "lsystem/grammar.hpp"

using namespace conifer::lsystem;

namespace {

double constantOf(const std::string& expr) {
    return parseGrammar("#define X " + expr + "\naxiom: A\n", "expr.lsys").constant("X");
}

} // namespace

TEST(LsystemExpression, FixedCases) {
    EXPECT_EQ(constantOf("2+3*4"), 14);
    EXPECT_EQ(constantOf("(2+3)*4"), 20);
    EXPECT_EQ(constantOf("10-4-3"), 3);   // left-associative
    EXPECT_EQ(constantOf("64/4/2"), 8);
    EXPECT_EQ(constantOf("2^3^2"), 512);  // right-associative
    EXPECT_EQ(constantOf("-2^2"), -4);    // power binds tighter than unary minus
    EXPECT_EQ(constantOf("2^-1"), 0.5);
    EXPECT_EQ(constantOf("--3"), 3);
    EXPECT_EQ(constantOf("7/2"), 3.5);
    EXPECT_EQ(constantOf("1 < 2 && 2 <= 2"), 1);
    EXPECT_EQ(constantOf("!(1 == 1) || 0"), 0);
    EXPECT_EQ(constantOf("1 || 0 && 0"), 1); // && binds tighter than ||
    EXPECT_EQ(constantOf("2 != 3"), 1);
    EXPECT_EQ(constantOf("3 > 2 == 1"), 1);
    EXPECT_EQ(constantOf("1 + 2 < 4"), 1);
    EXPECT_EQ(constantOf("min(3, max(1, 2))"), 2);
    EXPECT_EQ(constantOf("mod(-1, 3)"), 2);
    EXPECT_EQ(constantOf("mod(7.5, 2)"), 1.5);
    EXPECT_EQ(constantOf("floor(-1.5)"), -2);
    EXPECT_EQ(constantOf("ceil(1.2)"), 2);
    EXPECT_EQ(constantOf("sqrt(16) + abs(-3)"), 7);
    EXPECT_NEAR(constantOf("exp(log(5))"), 5, 1e-12);
    EXPECT_NEAR(constantOf("sin(PI/2)"), 1, 1e-15); // radians
    EXPECT_NEAR(constantOf("cos(PI)"), -1, 1e-15);
    EXPECT_NEAR(constantOf("tan(PI/4)"), 1, 1e-15);
    EXPECT_EQ(constantOf("1e3 + .5"), 1000.5);
    EXPECT_EQ(constantOf("2.5E-1"), 0.25);
}

TEST(LsystemExpression, FormalParametersAndConditions) {
    const std::string g = "#define K 10\n"
                          "axiom: A(3, 4) A(5, 1)\n"
                          "A(x, y) : x > y -> B(x - y, x * y + K)\n"
                          "A(x, y) : !(x > y) -> C(sqrt(x*x + y*y))\n";
    EXPECT_EQ(toString(derive(parseGrammar(g, "p.lsys"), 1, 0)), "C(5)B(4,15)");
}

namespace {

// A random expression tree over two variables x, y.
struct Node {
    enum Kind { Num, VarX, VarY, Neg, Not, Bin, Fn1, Fn2 } kind = Num;
    std::string op; // binary operator or function name
    double value = 0;
    std::unique_ptr<Node> a, b;
};

const char* kBinary[] = {"+", "-", "*", "/", "<", "<=", ">", ">=", "==", "!=", "&&", "||"};
const char* kFn1[] = {"sin", "cos", "abs", "floor", "ceil"};
const char* kFn2[] = {"min", "max"};

int precedence(const Node& n) {
    if (n.kind == Node::Neg || n.kind == Node::Not) return 7;
    if (n.kind != Node::Bin) return 9;
    const std::string& o = n.op;
    if (o == "||") return 1;
    if (o == "&&") return 2;
    if (o == "==" || o == "!=") return 3;
    if (o == "<" || o == "<=" || o == ">" || o == ">=") return 4;
    if (o == "+" || o == "-") return 5;
    return 6; // * /
}

std::unique_ptr<Node> randomTree(conifer::Rng& rng, int depth) {
    auto n = std::make_unique<Node>();
    const std::uint32_t pick = depth == 0 ? rng.below(3) : rng.below(10);
    switch (pick) {
    case 0: n->kind = Node::Num; n->value = std::floor(rng.uniform(0, 100)) / 8; break;
    case 1: n->kind = Node::VarX; break;
    case 2: n->kind = Node::VarY; break;
    case 3: n->kind = Node::Neg; n->a = randomTree(rng, depth - 1); break;
    case 4: n->kind = Node::Not; n->a = randomTree(rng, depth - 1); break;
    case 5:
        n->kind = Node::Fn1;
        n->op = kFn1[rng.below(5)];
        n->a = randomTree(rng, depth - 1);
        break;
    case 6:
        n->kind = Node::Fn2;
        n->op = kFn2[rng.below(2)];
        n->a = randomTree(rng, depth - 1);
        n->b = randomTree(rng, depth - 1);
        break;
    default:
        n->kind = Node::Bin;
        n->op = kBinary[rng.below(12)];
        n->a = randomTree(rng, depth - 1);
        n->b = randomTree(rng, depth - 1);
        // Keep divisions finite: divide by 1 + |b|.
        if (n->op == "/") {
            auto d = std::make_unique<Node>();
            d->kind = Node::Bin;
            d->op = "+";
            d->a = std::make_unique<Node>();
            d->a->value = 1;
            d->b = std::make_unique<Node>();
            d->b->kind = Node::Fn1;
            d->b->op = "abs";
            d->b->a = std::move(n->b);
            n->b = std::move(d);
        }
    }
    return n;
}

std::string print(const Node& n) {
    auto wrap = [](const Node& child, bool parens) {
        return parens ? "(" + print(child) + ")" : print(child);
    };
    switch (n.kind) {
    case Node::Num: {
        char buf[32];
        std::snprintf(buf, sizeof buf, "%.17g", n.value);
        return buf;
    }
    case Node::VarX: return "x";
    case Node::VarY: return "y";
    case Node::Neg: return "-" + wrap(*n.a, precedence(*n.a) < 7);
    case Node::Not: return "!" + wrap(*n.a, precedence(*n.a) < 7);
    case Node::Fn1: return n.op + "(" + print(*n.a) + ")";
    case Node::Fn2: return n.op + "(" + print(*n.a) + ", " + print(*n.b) + ")";
    case Node::Bin: {
        const int p = precedence(n);
        // Left-associative: a right operand of the same level needs parentheses.
        return wrap(*n.a, precedence(*n.a) < p) + " " + n.op + " " +
               wrap(*n.b, precedence(*n.b) <= p);
    }
    }
    return "";
}

double eval(const Node& n, double x, double y) {
    switch (n.kind) {
    case Node::Num: return n.value;
    case Node::VarX: return x;
    case Node::VarY: return y;
    case Node::Neg: return -eval(*n.a, x, y);
    case Node::Not: return eval(*n.a, x, y) == 0.0 ? 1.0 : 0.0;
    case Node::Fn1: {
        const double a = eval(*n.a, x, y);
        if (n.op == "sin") return std::sin(a);
        if (n.op == "cos") return std::cos(a);
        if (n.op == "abs") return std::fabs(a);
        if (n.op == "floor") return std::floor(a);
        return std::ceil(a);
    }
    case Node::Fn2: {
        const double a = eval(*n.a, x, y), b = eval(*n.b, x, y);
        return n.op == "min" ? std::fmin(a, b) : std::fmax(a, b);
    }
    case Node::Bin: {
        const double a = eval(*n.a, x, y), b = eval(*n.b, x, y);
        const std::string& o = n.op;
        if (o == "+") return a + b;
        if (o == "-") return a - b;
        if (o == "*") return a * b;
        if (o == "/") return a / b;
        if (o == "<") return a < b;
        if (o == "<=") return a <= b;
        if (o == ">") return a > b;
        if (o == ">=") return a >= b;
        if (o == "==") return a == b;
        if (o == "!=") return a != b;
        if (o == "&&") return (a != 0) && (b != 0);
        return (a != 0) || (b != 0);
    }
    }
    return 0;
}

} // namespace

// 2000 random expressions of depth <= 6: the compiled program gives the same double as
// the tree (the same operations in the same order, so bit-identical).
TEST(LsystemExpression, RandomExpressionsMatchDirectEvaluation) {
    conifer::Rng rng(2024);
    int checked = 0;
    for (int trial = 0; trial < 2000; ++trial) {
        const auto tree = randomTree(rng, 1 + static_cast<int>(rng.below(6)));
        const double x = rng.uniform(-4, 4), y = rng.uniform(-4, 4);
        const std::string text = print(*tree);
        const std::string g = "axiom: A(" + std::to_string(x) + ", " + std::to_string(y) +
                              ")\nA(x, y) -> R(" + text + ")\n";
        const Grammar grammar = parseGrammar(g, "random.lsys");
        const ModuleString s = derive(grammar, 1, 0);
        ASSERT_EQ(s.size(), 1u) << text;
        const Module axiom = grammar.axiom()[0];
        const double expected = eval(*tree, axiom.params[0], axiom.params[1]);
        ASSERT_EQ(s[0].params[0], expected) << text << " at x=" << x << " y=" << y;
        ++checked;
    }
    EXPECT_EQ(checked, 2000);
}

// Expression depth is bounded at parse time (the evaluator is a loop, the parser a
// recursion of bounded depth): 64 levels pass, 65 are an InputError at the deep column.
TEST(LsystemExpression, NestingDepthIsBounded) {
    auto nested = [](int levels) {
        return std::string(levels - 1, '(') + "1" + std::string(levels - 1, ')');
    };
    EXPECT_EQ(constantOf(nested(64)), 1);
    try {
        constantOf(nested(65));
        FAIL() << "65 levels must be rejected";
    } catch (const conifer::InputError& e) {
        EXPECT_NE(std::string(e.what()).find("nested too deeply"), std::string::npos) << e.what();
        EXPECT_EQ(e.where(), "expr.lsys:1:" + std::to_string(11 + 64));
    }
    // A 100 000-deep unary chain is rejected just as fast, without recursing 100 000 times.
    EXPECT_THROW(constantOf(std::string(100000, '-') + "1"), conifer::InputError);
    EXPECT_THROW(constantOf(std::string(100000, '(') + "1"), conifer::InputError);
    // Long flat chains are loops, not recursion: 10 000 terms are fine.
    std::string sum = "1";
    for (int i = 0; i < 9999; ++i) sum += "+1";
    EXPECT_EQ(constantOf(sum), 10000);
}
