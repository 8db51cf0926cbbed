#pragma once
// A module of a parametric L-system string: a symbol with real parameters, e.g. F(2.5),
// +(30), M1, L2(0.4). The derivation produces a ModuleString; the turtle (src/forest/)
// interprets it. Symbols are short names: one turtle character (F f + - & ^ \ / | [ ] !)
// or a letter followed by optional digits (A, B, M1, D2, L1).
#include <string>
#include <vector>

namespace conifer::lsystem {

struct Module {
    std::string symbol;
    std::vector<double> params;

    bool operator==(const Module&) const = default;
};

using ModuleString = std::vector<Module>;

} // namespace conifer::lsystem
