// Parallel rewriting of an L-system string (ABOP §1.2), with brackets, parameters
// (§1.10), stochastic rules (§1.7) and contexts (§1.8). The string is held compactly
// (a symbol id per module, parameters in one flat array) while deriving, and only the
// final string is expanded into a ModuleString.
#include "lsystem/derive.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>

#include "core/error.hpp"
#include "core/rng.hpp"

namespace conifer::lsystem {

namespace {

constexpr SymbolId kNoSymbol = std::numeric_limits<SymbolId>::max();
constexpr std::size_t kNone = std::numeric_limits<std::size_t>::max();      // no position
constexpr std::size_t kUnmatched = std::numeric_limits<std::size_t>::max(); // bracket

struct CompactString {
    std::vector<SymbolId> symbols;
    std::vector<std::uint32_t> firstParam; // index into params of each module's first one
    std::vector<double> params;

    std::size_t size() const { return symbols.size(); }
    std::size_t paramCount(std::size_t i) const {
        const std::size_t end = i + 1 < size() ? firstParam[i + 1] : params.size();
        return end - firstParam[i];
    }
    const double* paramsOf(std::size_t i) const { return params.data() + firstParam[i]; }
};

std::string formatNumber(double v) {
    char buf[64];
    auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
    return std::string(buf, ec == std::errc() ? end : buf);
}

// Grows a vector geometrically but never past `limit` elements of capacity, so that the
// limit check made before each append also bounds the memory actually allocated.
template <class T>
void reserveFor(std::vector<T>& v, std::size_t needed, std::size_t limit) {
    if (needed <= v.capacity()) return;
    v.reserve(std::min(std::max(needed, 2 * v.capacity()), std::max(limit, needed)));
}

class Deriver {
public:
    Deriver(const Grammar& g, const DeriveLimits& limits, std::uint64_t seed)
        : g_(g), limits_(limits), rng_(seed) {
        open_ = lookup("[");
        close_ = lookup("]");
        cut_ = lookup("%");
    }

    // ABOP's cut symbol `%` (as in cpfg): after each step (and on the axiom), every `%` and
    // everything after it up to the end of its branch is erased; the branch's `]` stays, and a
    // `%` outside any branch erases the rest of the string. Nested `%` in the erased part are
    // erased with it. In place, one pass, O(n).
    void applyCut(CompactString& s) const {
        if (cut_ == kNoSymbol) return;
        std::size_t kept = 0, keptParams = 0;
        int depth = 0, cutDepth = -1; // cutDepth >= 0: erasing until this branch closes
        for (std::size_t i = 0; i < s.size(); ++i) {
            const SymbolId sym = s.symbols[i];
            if (cutDepth >= 0) {
                if (sym == open_) ++depth;
                if (sym != close_) continue;
                if (depth-- != cutDepth) continue;
                cutDepth = -1; // the ']' that closes the cut branch is kept
            } else if (sym == cut_) {
                cutDepth = depth;
                continue;
            } else if (sym == open_) {
                ++depth;
            } else if (sym == close_) {
                --depth;
            }
            const std::size_t count = s.paramCount(i);
            const std::size_t first = s.firstParam[i];
            s.symbols[kept] = sym;
            s.firstParam[kept] = static_cast<std::uint32_t>(keptParams);
            std::copy(s.params.begin() + first, s.params.begin() + first + count,
                      s.params.begin() + keptParams);
            ++kept;
            keptParams += count;
        }
        s.symbols.resize(kept);
        s.firstParam.resize(kept);
        s.params.resize(keptParams);
    }

    CompactString axiom() {
        CompactString s;
        int depth = 0;
        step_ = 0;
        for (std::size_t i = 0; i < g_.axiomSymbols.size(); ++i) {
            checkModuleLimit(s.size() + 1);
            checkParamLimit(s.params.size() + g_.axiomParams[i].size());
            s.symbols.push_back(g_.axiomSymbols[i]);
            s.firstParam.push_back(static_cast<std::uint32_t>(s.params.size()));
            s.params.insert(s.params.end(), g_.axiomParams[i].begin(), g_.axiomParams[i].end());
            trackDepth(g_.axiomSymbols[i], depth);
        }
        applyCut(s);
        return s;
    }

    // One parallel rewriting step; returns false when no rule applied (a fixed point).
    bool step(const CompactString& cur, CompactString& next, int stepNumber) {
        step_ = stepNumber;
        next.symbols.clear();
        next.firstParam.clear();
        next.params.clear();
        if (g_.hasContextRules) computeBracketMatches(cur);
        int depth = 0;
        bool anyApplied = false;
        for (std::size_t i = 0; i < cur.size(); ++i) {
            const Successor* succ = chooseSuccessor(cur, i);
            if (!succ) {
                append(next, cur.symbols[i], cur.paramsOf(i), cur.paramCount(i), depth);
                continue;
            }
            anyApplied = true;
            reserveFor(next.symbols, next.size() + succ->modules.size(), limits_.maxModules);
            reserveFor(next.firstParam, next.size() + succ->modules.size(), limits_.maxModules);
            for (const SuccessorModule& m : succ->modules) {
                checkModuleLimit(next.size() + 1);
                checkParamLimit(next.params.size() + m.params.size());
                reserveFor(next.params, next.params.size() + m.params.size(),
                           limits_.maxParameters);
                next.symbols.push_back(m.symbol);
                next.firstParam.push_back(static_cast<std::uint32_t>(next.params.size()));
                for (const Expression& e : m.params) {
                    const double v = e.evaluate(bound_);
                    if (!std::isfinite(v))
                        throw InputError(where(m.at), "a parameter of '" + g_.symbols[m.symbol] +
                                                          "' evaluates to " + formatNumber(v) +
                                                          " at derivation step " +
                                                          std::to_string(step_));
                    next.params.push_back(v);
                }
                trackDepth(m.symbol, depth);
            }
        }
        applyCut(next);
        return anyApplied;
    }

private:
    SymbolId lookup(const char* name) const {
        auto it = g_.symbolIds.find(name);
        return it == g_.symbolIds.end() ? kNoSymbol : it->second;
    }

    std::string where(SourceLocation at) const {
        return g_.sourceName + ":" + std::to_string(at.line) + ":" + std::to_string(at.column);
    }

    void checkModuleLimit(std::size_t count) const {
        if (count > limits_.maxModules)
            throw InputError(g_.sourceName,
                             "derivation step " + std::to_string(step_) + " makes more than " +
                                 std::to_string(limits_.maxModules) +
                                 " modules (module limit " + std::to_string(limits_.maxModules) +
                                 "; derive fewer steps or raise the limit)");
    }
    void checkParamLimit(std::size_t count) const {
        if (count > limits_.maxParameters)
            throw InputError(g_.sourceName,
                             "derivation step " + std::to_string(step_) + " makes more than " +
                                 std::to_string(limits_.maxParameters) +
                                 " parameters (parameter limit " +
                                 std::to_string(limits_.maxParameters) + ")");
    }
    void trackDepth(SymbolId s, int& depth) const {
        if (s == open_ && ++depth > limits_.maxDepth)
            throw InputError(g_.sourceName, "derivation step " + std::to_string(step_) +
                                                " nests brackets " + std::to_string(depth) +
                                                " deep, over the depth limit of " +
                                                std::to_string(limits_.maxDepth));
        if (s == close_) --depth;
    }

    void append(CompactString& next, SymbolId s, const double* params, std::size_t count,
                int& depth) {
        checkModuleLimit(next.size() + 1);
        checkParamLimit(next.params.size() + count);
        reserveFor(next.symbols, next.size() + 1, limits_.maxModules);
        reserveFor(next.firstParam, next.size() + 1, limits_.maxModules);
        reserveFor(next.params, next.params.size() + count, limits_.maxParameters);
        next.symbols.push_back(s);
        next.firstParam.push_back(static_cast<std::uint32_t>(next.params.size()));
        next.params.insert(next.params.end(), params, params + count);
        trackDepth(s, depth);
    }

    // Bracket matches, then for every position the nearest module a context may match
    // there (ABOP §1.8: whole branches skipped, #ignore symbols and '[' skipped on the
    // left; side branches and #ignore symbols skipped on the right, and ']' ends the
    // branch). Precomputed once per step, in O(n), so that matching a context costs one
    // look-up per context module: walking over the skipped modules for every module of the
    // string made a step quadratic (a string of 2^16 ignored modules took seconds, 2^21
    // hours; see tests/fuzz/test_fuzz_findings.cpp).
    void computeBracketMatches(const CompactString& s) {
        const std::size_t n = s.size();
        match_.assign(n, kUnmatched);
        stack_.clear();
        for (std::size_t i = 0; i < n; ++i) {
            if (s.symbols[i] == open_) stack_.push_back(i);
            else if (s.symbols[i] == close_ && !stack_.empty()) {
                match_[i] = stack_.back();
                match_[stack_.back()] = i;
                stack_.pop_back();
            }
        }
        // leftCandidate_[j]: the last position <= j a left context may match, or kNone.
        leftCandidate_.assign(n, kNone);
        for (std::size_t j = 0; j < n; ++j) {
            const SymbolId sym = s.symbols[j];
            if (sym == close_) {
                // Skip the whole branch [ ... ] that ends here (an unmatched ']' ends the
                // search, as nothing before it is on the path to the root).
                leftCandidate_[j] = match_[j] == kUnmatched || match_[j] == 0
                                        ? kNone
                                        : leftCandidate_[match_[j] - 1];
            } else if (sym == open_ || g_.ignoredInContext[sym]) {
                leftCandidate_[j] = j == 0 ? kNone : leftCandidate_[j - 1];
            } else {
                leftCandidate_[j] = j;
            }
        }
        // rightCandidate_[j]: the first position >= j a right context may match, or kNone
        // at the end of the string or of the branch.
        rightCandidate_.assign(n, kNone);
        for (std::size_t j = n; j-- > 0;) {
            const SymbolId sym = s.symbols[j];
            if (sym == open_) {
                const std::size_t after = match_[j] == kUnmatched ? n : match_[j] + 1;
                rightCandidate_[j] = after < n ? rightCandidate_[after] : kNone;
            } else if (sym == close_) {
                rightCandidate_[j] = kNone; // end of this branch
            } else if (g_.ignoredInContext[sym]) {
                rightCandidate_[j] = j + 1 < n ? rightCandidate_[j + 1] : kNone;
            } else {
                rightCandidate_[j] = j;
            }
        }
    }

    // ABOP §1.8 with brackets: the left context is looked for along the path to the
    // root (skipping whole branches before the module and stepping out of the branch the
    // module is in); the right context along the same branch, skipping side branches.
    // #ignore symbols are skipped in both.
    bool matchLeft(const CompactString& s, std::size_t i, const Production& p) {
        std::size_t j = i == 0 ? kNone : leftCandidate_[i - 1];
        for (std::size_t k = p.leftContext.size(); k-- > 0;) {
            if (j == kNone) return false;
            const PatternModule& want = p.leftContext[k];
            if (s.symbols[j] != want.symbol || s.paramCount(j) != std::size_t(want.arity))
                return false;
            contextIndex_[k] = j;
            j = j == 0 ? kNone : leftCandidate_[j - 1];
        }
        return true;
    }
    bool matchRight(const CompactString& s, std::size_t i, const Production& p) {
        std::size_t j = i + 1 < s.size() ? rightCandidate_[i + 1] : kNone;
        for (std::size_t k = 0; k < p.rightContext.size(); ++k) {
            if (j == kNone) return false;
            const PatternModule& want = p.rightContext[k];
            if (s.symbols[j] != want.symbol || s.paramCount(j) != std::size_t(want.arity))
                return false;
            contextIndex_[p.leftContext.size() + 1 + k] = j;
            j = j + 1 < s.size() ? rightCandidate_[j + 1] : kNone;
        }
        return true;
    }

    // The first production (in file order) whose predecessor, contexts and condition
    // match module i; binds its formal parameters into bound_.
    const Successor* chooseSuccessor(const CompactString& s, std::size_t i) {
        const SymbolId sym = s.symbols[i];
        if (sym >= g_.productionsBySymbol.size()) return nullptr;
        for (std::size_t index : g_.productionsBySymbol[sym]) {
            const Production& p = g_.productions[index];
            if (s.paramCount(i) != std::size_t(p.predecessor.arity)) continue;
            contextIndex_.resize(p.leftContext.size() + 1 + p.rightContext.size());
            if (!p.leftContext.empty() && !matchLeft(s, i, p)) continue;
            if (!p.rightContext.empty() && !matchRight(s, i, p)) continue;
            contextIndex_[p.leftContext.size()] = i;
            bound_.clear();
            for (std::size_t idx : contextIndex_)
                bound_.insert(bound_.end(), s.paramsOf(idx), s.paramsOf(idx) + s.paramCount(idx));
            if (p.condition && p.condition->evaluate(bound_) == 0.0) continue;
            if (!p.stochastic) return &p.successors.front();
            // ABOP §1.7: choose an alternative with its probability.
            const double r = rng_.uniform();
            double cumulative = 0.0;
            for (const Successor& alt : p.successors) {
                cumulative += alt.probability;
                if (r < cumulative) return &alt;
            }
            return &p.successors.back(); // rounding: the probabilities sum to 1 +- 1e-9
        }
        return nullptr;
    }

    const Grammar& g_;
    const DeriveLimits& limits_;
    Rng rng_;
    SymbolId open_ = kNoSymbol, close_ = kNoSymbol, cut_ = kNoSymbol;
    int step_ = 0;
    std::vector<double> bound_;
    std::vector<std::size_t> contextIndex_;
    std::vector<std::size_t> match_;
    std::vector<std::size_t> stack_;
    std::vector<std::size_t> leftCandidate_, rightCandidate_;
};

} // namespace

ModuleString derive(const Grammar& grammar, int steps, std::uint64_t seed,
                    const DeriveLimits& limits) {
    if (steps < 0) steps = grammar.steps;
    if (steps > limits.maxSteps)
        throw InputError(grammar.sourceName, std::to_string(steps) +
                                                 " derivation steps, over the limit of " +
                                                 std::to_string(limits.maxSteps));
    Deriver deriver(grammar, limits, seed);
    CompactString cur = deriver.axiom(), next;
    for (int step = 1; step <= steps; ++step) {
        const bool changed = deriver.step(cur, next, step);
        std::swap(cur, next);
        if (!changed) break; // no rule applies to any module: later steps change nothing
    }
    ModuleString out;
    out.reserve(cur.size());
    for (std::size_t i = 0; i < cur.size(); ++i)
        out.push_back({grammar.symbols[cur.symbols[i]],
                       std::vector<double>(cur.paramsOf(i), cur.paramsOf(i) + cur.paramCount(i))});
    return out;
}

std::string toString(const ModuleString& modules) {
    std::string out;
    for (const Module& m : modules) {
        out += m.symbol;
        if (m.params.empty()) continue;
        out += '(';
        for (std::size_t k = 0; k < m.params.size(); ++k) {
            if (k) out += ',';
            out += formatNumber(m.params[k]);
        }
        out += ')';
    }
    return out;
}

std::map<std::string, std::size_t> countModules(const ModuleString& modules) {
    std::map<std::string, std::size_t> counts;
    for (const Module& m : modules) ++counts[m.symbol];
    return counts;
}

} // namespace conifer::lsystem
