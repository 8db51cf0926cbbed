#pragma once
// Arithmetic expressions of a parametric L-system (ABOP §1.10): successor parameters,
// conditions, probabilities, #define values and `steps:`. An expression is compiled once,
// at parse time, to a flat stack program; evaluation is a loop, never a recursion, and
// the compiler bounds both the nesting depth and the stack size, so no grammar can make
// evaluation overflow the C++ stack.
//
// Language (all values are doubles; a truth value is 1 or 0, any non-zero is true):
//   numbers 3, 2.5, 1e-3; names: formal parameters of the predecessor, then #define
//   constants, then the built-in PI;
//   binary, loosest first: ||  &&  == !=  < <= > >=  + -  * /  ^ (power, right-assoc.)
//   unary - and ! bind looser than ^ (so -2^2 = -4, as in mathematics);
//   functions sin cos tan (RADIANS), sqrt abs exp log floor ceil, min max mod (two args;
//   mod(a, b) = a - b*floor(a/b)).
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace conifer::lsystem {

class Expression {
public:
    enum class Op : std::uint8_t {
        Const, Arg, Neg, Not, Add, Sub, Mul, Div, Pow, Lt, Le, Gt, Ge, Eq, Ne, And, Or,
        Sin, Cos, Tan, Sqrt, Abs, Exp, Log, Floor, Ceil, Min, Max, Mod,
    };
    struct Instr {
        Op op;
        std::uint32_t arg = 0; // Arg: parameter index
        double value = 0.0;    // Const
    };

    // Deepest nesting (parentheses, unary operators, power chains, function calls) the
    // parser accepts, and the largest evaluation stack it lets a program need.
    static constexpr int kMaxDepth = 64;
    static constexpr int kMaxStack = 128;

    Expression() = default;
    explicit Expression(double constant) : code_{{Op::Const, 0, constant}}, maxStack_(1) {}
    Expression(std::vector<Instr> code, int maxStack);

    // `args` are the bound formal parameters, in the order the compiler numbered them.
    double evaluate(std::span<const double> args) const;

    bool isConstant() const { return code_.size() == 1 && code_[0].op == Op::Const; }
    bool empty() const { return code_.empty(); }
    const std::vector<Instr>& code() const { return code_; }

private:
    std::vector<Instr> code_;
    [[maybe_unused]] int maxStack_ = 0; // checked by an assert only (unused under NDEBUG)
};

} // namespace conifer::lsystem
