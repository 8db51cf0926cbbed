#include "lsystem/expression.hpp"

#include <array>
#include <cassert>
#include <cmath>

namespace conifer::lsystem {

Expression::Expression(std::vector<Instr> code, int maxStack)
    : code_(std::move(code)), maxStack_(maxStack) {
    assert(maxStack_ <= kMaxStack);
}

double Expression::evaluate(std::span<const double> args) const {
    std::array<double, kMaxStack> stack;
    int top = 0; // number of values on the stack
    for (const Instr& in : code_) {
        switch (in.op) {
        case Op::Const: stack[top++] = in.value; continue;
        case Op::Arg:
            assert(in.arg < args.size());
            stack[top++] = args[in.arg];
            continue;
        default: break;
        }
        double& a = stack[top - 1];
        switch (in.op) {
        case Op::Neg: a = -a; continue;
        case Op::Not: a = (a == 0.0) ? 1.0 : 0.0; continue;
        case Op::Sin: a = std::sin(a); continue;
        case Op::Cos: a = std::cos(a); continue;
        case Op::Tan: a = std::tan(a); continue;
        case Op::Sqrt: a = std::sqrt(a); continue;
        case Op::Abs: a = std::fabs(a); continue;
        case Op::Exp: a = std::exp(a); continue;
        case Op::Log: a = std::log(a); continue;
        case Op::Floor: a = std::floor(a); continue;
        case Op::Ceil: a = std::ceil(a); continue;
        default: break;
        }
        // Binary: pop b, combine into the new top.
        const double b = stack[--top];
        double& l = stack[top - 1];
        switch (in.op) {
        case Op::Add: l = l + b; break;
        case Op::Sub: l = l - b; break;
        case Op::Mul: l = l * b; break;
        case Op::Div: l = l / b; break;
        case Op::Pow: l = std::pow(l, b); break;
        case Op::Lt: l = l < b; break;
        case Op::Le: l = l <= b; break;
        case Op::Gt: l = l > b; break;
        case Op::Ge: l = l >= b; break;
        case Op::Eq: l = l == b; break;
        case Op::Ne: l = l != b; break;
        case Op::And: l = (l != 0.0) && (b != 0.0); break;
        case Op::Or: l = (l != 0.0) || (b != 0.0); break;
        case Op::Min: l = std::fmin(l, b); break;
        case Op::Max: l = std::fmax(l, b); break;
        case Op::Mod: l = l - b * std::floor(l / b); break;
        default: assert(false && "unary or push op in binary position");
        }
    }
    assert(top == 1);
    return stack[0];
}

} // namespace conifer::lsystem
