#pragma once
// Derivation of an L-system string (ABOP §1.2: every module is rewritten in parallel at
// each step), bounded so that no grammar can exhaust memory or time.
#include <cstddef>
#include <cstdint>
#include <map>
#include <string>

#include "lsystem/grammar.hpp"
#include "lsystem/module.hpp"

namespace conifer::lsystem {

struct DeriveLimits {
    // Largest string any step may produce. Checked while appending, before the memory
    // is taken: the derivation stops with an InputError naming the step and both numbers.
    std::size_t maxModules = 5'000'000;
    // Total parameters over the string (a module may carry several).
    std::size_t maxParameters = 20'000'000;
    // Deepest bracket nesting [ [ [ ... ] ] ] allowed in any step's string.
    int maxDepth = 1024;
    // Largest number of steps (the string stops early once no rule applies any more).
    int maxSteps = 10'000;
};

// Derives `steps` steps from the axiom (steps < 0: use the grammar's `steps:`).
// Stochastic rules draw from one conifer::Rng seeded with `seed`, one draw per rewritten
// module in string order, so the same seed gives the same string on every machine.
ModuleString derive(const Grammar& grammar, int steps, std::uint64_t seed,
                    const DeriveLimits& limits = {});

// "F(1.5)+(30)[-F]A": numbers in the shortest form that reads back exactly, so
// parseModuleString(toString(s)) == s.
std::string toString(const ModuleString& modules);

// Number of modules of each symbol.
std::map<std::string, std::size_t> countModules(const ModuleString& modules);

} // namespace conifer::lsystem
