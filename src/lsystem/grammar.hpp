#pragma once
// A bracketed, parametric, stochastic, context-sensitive L-system grammar after
// Prusinkiewicz & Lindenmayer, "The Algorithmic Beauty of Plants" (ABOP), ch. 1.
// The file format is described in docs/lsystem.md; in short:
//
//   # a comment (from '#' not followed by a letter, to the end of the line)
//   #define ANGLE 22.5          constants; values may use earlier constants
//   #ignore: + - F              symbols that context matching skips (ABOP §1.8)
//   #strict                     every letter symbol needs a rule or a #symbols entry
//   #symbols: N M1 M2           terminals declared for #strict
//   axiom: F(1) A(1, 0)         (or `w:`)
//   steps: 5                    default derivation length (an expression of constants)
//   A(x, y) : y <= 3 -> A(x*2, x+y)              rule with a condition
//   B < A > C -> A B                             context-sensitive rule
//   F -> (0.33) F[+F]F  |  F -> (0.67) F[-F]F    stochastic (one rule per line)
//
// Errors are conifer::InputError("file:line:col", reason).
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "lsystem/expression.hpp"
#include "lsystem/module.hpp"

namespace conifer::lsystem {

struct SourceLocation {
    int line = 0;
    int column = 0;
};

using SymbolId = std::uint32_t;

// A module of a successor: its parameters are expressions of the predecessor's formal
// parameters (numbered left context, predecessor, right context, in that order).
struct SuccessorModule {
    SymbolId symbol = 0;
    std::vector<Expression> params;
    SourceLocation at;
};

// A module of a predecessor or of a context: a symbol and how many formal parameters.
struct PatternModule {
    SymbolId symbol = 0;
    int arity = 0;
};

struct Successor {
    double probability = 1.0;
    std::vector<SuccessorModule> modules;
    SourceLocation at;
};

// All the rules of a file that share a predecessor, contexts and condition: one
// deterministic successor, or stochastic alternatives whose probabilities sum to 1.
struct Production {
    std::vector<PatternModule> leftContext;  // in string order
    PatternModule predecessor;
    std::vector<PatternModule> rightContext; // in string order
    std::optional<Expression> condition;
    int formalCount = 0; // parameters bound: left context + predecessor + right context
    std::vector<Successor> successors;
    bool stochastic = false;
    SourceLocation at;
};

struct Grammar {
    std::string sourceName;
    std::vector<std::string> symbols;          // SymbolId -> name
    std::map<std::string, SymbolId> symbolIds; // name -> SymbolId
    std::vector<Production> productions;       // in file order: the first that applies wins
    std::vector<std::vector<std::size_t>> productionsBySymbol; // SymbolId -> indices
    std::vector<bool> ignoredInContext;        // SymbolId -> #ignore
    std::vector<SymbolId> axiomSymbols;
    std::vector<std::vector<double>> axiomParams;
    int steps = 1; // the file's `steps:`, 1 when absent
    std::map<std::string, double> constants;   // #define values after overrides
    bool hasContextRules = false;

    ModuleString axiom() const;
    // Value of a #define (after overrides); InputError when the grammar has none.
    double constant(const std::string& name) const;
};

// `overrides` replace #define values by name (for scene files: BRANCHES, CONES, ...);
// later #defines that use them see the new values. Naming a constant the grammar does
// not #define is an InputError, so that a scene's typo does not pass silently.
Grammar parseGrammar(std::string_view text, std::string sourceName,
                     const std::map<std::string, double>& overrides = {});
Grammar loadGrammar(const std::filesystem::path& file,
                    const std::map<std::string, double>& overrides = {});

// Parses a plain module string such as "F(1.5)+(30)[-F]A" (numbers only, no names):
// the inverse of toString().
ModuleString parseModuleString(std::string_view text, std::string sourceName);

} // namespace conifer::lsystem
