// Parser of the L-system grammar format (see grammar.hpp and docs/lsystem.md). One pass
// over the lines; every error names file:line:column.
#include "lsystem/grammar.hpp"

#include <charconv>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>
#include <system_error>

#include "core/error.hpp"

namespace conifer::lsystem {

namespace {

// ABOP's turtle symbols (Table 1.1 and §1.5), with `$` (roll until the left vector is
// horizontal, ABOP p. 57) and `%` (cut the rest of the branch, applied while deriving).
constexpr std::string_view kTurtleSymbols = "Ff+-&^\\/|[]!$%";

bool isTurtleSymbol(std::string_view name) {
    return name.size() == 1 && kTurtleSymbols.find(name[0]) != std::string_view::npos;
}
bool isLetter(char c) { return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z'); }
bool isDigit(char c) { return c >= '0' && c <= '9'; }
bool isIdentStart(char c) { return isLetter(c) || c == '_'; }
bool isIdentChar(char c) { return isIdentStart(c) || isDigit(c); }
bool isSpace(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; }

std::string formatNumber(double v) {
    char buf[64];
    auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
    return std::string(buf, ec == std::errc() ? end : buf);
}

// Formal parameters a rule binds, by name, numbered in pattern order.
struct Scope {
    const std::map<std::string, int>* formals = nullptr;
    const std::map<std::string, double>* constants = nullptr;
    // When set, naming a formal parameter is an error with this reason.
    const char* constantOnlyReason = nullptr;
};

struct FunctionInfo {
    std::string_view name;
    Expression::Op op;
    int arity;
};
constexpr FunctionInfo kFunctions[] = {
    {"sin", Expression::Op::Sin, 1},     {"cos", Expression::Op::Cos, 1},
    {"tan", Expression::Op::Tan, 1},     {"sqrt", Expression::Op::Sqrt, 1},
    {"abs", Expression::Op::Abs, 1},     {"exp", Expression::Op::Exp, 1},
    {"log", Expression::Op::Log, 1},     {"floor", Expression::Op::Floor, 1},
    {"ceil", Expression::Op::Ceil, 1},   {"min", Expression::Op::Min, 2},
    {"max", Expression::Op::Max, 2},     {"mod", Expression::Op::Mod, 2},
};

// A cursor on one line of the grammar, with the file's error context.
class LineParser {
public:
    LineParser(const std::string& source, int lineNo, std::string_view line, std::size_t pos)
        : source_(source), lineNo_(lineNo), line_(line), pos_(pos) {}

    [[noreturn]] void fail(std::size_t pos, const std::string& reason) const {
        throw InputError(source_ + ":" + std::to_string(lineNo_) + ":" + std::to_string(pos + 1),
                         reason);
    }
    SourceLocation at(std::size_t pos) const {
        return {lineNo_, static_cast<int>(pos) + 1};
    }

    void skipSpace() {
        while (pos_ < line_.size() && isSpace(line_[pos_])) ++pos_;
    }
    bool atEnd() {
        skipSpace();
        return pos_ >= line_.size();
    }
    char peek() {
        skipSpace();
        return pos_ < line_.size() ? line_[pos_] : '\0';
    }
    bool accept(std::string_view token) {
        skipSpace();
        if (line_.substr(pos_, token.size()) == token) {
            pos_ += token.size();
            return true;
        }
        return false;
    }
    void expect(std::string_view token, const char* what) {
        if (!accept(token)) fail(pos_, std::string("expected ") + what);
    }
    std::size_t pos() const { return pos_; }
    void setPos(std::size_t p) { pos_ = p; }
    std::string_view line() const { return line_; }

    std::string identifier() {
        skipSpace();
        const std::size_t start = pos_;
        if (pos_ >= line_.size() || !isIdentStart(line_[pos_])) fail(pos_, "expected a name");
        while (pos_ < line_.size() && isIdentChar(line_[pos_])) ++pos_;
        return std::string(line_.substr(start, pos_ - start));
    }

    // A module name: one turtle character, or a letter followed by optional digits.
    std::string moduleName() {
        skipSpace();
        const std::size_t start = pos_;
        const char c = pos_ < line_.size() ? line_[pos_] : '\0';
        if (isLetter(c)) {
            ++pos_;
            while (pos_ < line_.size() && isDigit(line_[pos_])) ++pos_;
        } else if (c != '\0' && kTurtleSymbols.find(c) != std::string_view::npos) {
            ++pos_;
        } else if (c == ')') {
            fail(start, "unbalanced ')'");
        } else {
            fail(start, std::string("unknown symbol '") + c + "'");
        }
        return std::string(line_.substr(start, pos_ - start));
    }

    double number() {
        skipSpace();
        const std::size_t start = pos_;
        while (pos_ < line_.size() && isDigit(line_[pos_])) ++pos_;
        if (pos_ < line_.size() && line_[pos_] == '.') {
            ++pos_;
            while (pos_ < line_.size() && isDigit(line_[pos_])) ++pos_;
        }
        if (pos_ < line_.size() && (line_[pos_] == 'e' || line_[pos_] == 'E')) {
            ++pos_;
            if (pos_ < line_.size() && (line_[pos_] == '+' || line_[pos_] == '-')) ++pos_;
            if (pos_ >= line_.size() || !isDigit(line_[pos_]))
                fail(start, "bad number '" + std::string(line_.substr(start, pos_ - start)) +
                                "': exponent has no digits");
            while (pos_ < line_.size() && isDigit(line_[pos_])) ++pos_;
        }
        if (pos_ < line_.size() && (isIdentChar(line_[pos_]) || line_[pos_] == '.')) {
            std::size_t end = pos_;
            while (end < line_.size() && (isIdentChar(line_[end]) || line_[end] == '.')) ++end;
            fail(start, "bad number '" + std::string(line_.substr(start, end - start)) + "'");
        }
        double value = 0.0;
        const char* first = line_.data() + start;
        auto [ptr, ec] = std::from_chars(first, line_.data() + pos_, value);
        if (ec == std::errc::result_out_of_range || (ec == std::errc() && !std::isfinite(value)))
            fail(start, "bad number '" + std::string(line_.substr(start, pos_ - start)) +
                            "': out of range");
        if (ec != std::errc() || ptr != line_.data() + pos_)
            fail(start, "bad number '" + std::string(line_.substr(start, pos_ - start)) + "'");
        return value;
    }

    // Expression up to (not including) a ',' ')' or the end of the line, at depth 0.
    Expression expression(const Scope& scope) {
        scope_ = &scope;
        code_.clear();
        height_ = 0;
        maxHeight_ = 0;
        depth_ = 0;
        const std::size_t start = pos_;
        parseOr();
        bool usesArgs = false;
        for (const auto& in : code_) usesArgs = usesArgs || in.op == Expression::Op::Arg;
        Expression e(std::move(code_), maxHeight_);
        code_ = {};
        if (!usesArgs) {
            // Constant folding: also catches a constant that is not a finite number.
            const double v = e.evaluate({});
            if (!std::isfinite(v))
                fail(start, "expression '" + trimmed(start, pos_) + "' evaluates to " +
                                formatNumber(v));
            return Expression(v);
        }
        return e;
    }

    std::string trimmed(std::size_t from, std::size_t to) const {
        while (from < to && isSpace(line_[from])) ++from;
        while (to > from && isSpace(line_[to - 1])) --to;
        return std::string(line_.substr(from, to - from));
    }

private:
    void emit(Expression::Op op, std::uint32_t arg = 0, double value = 0.0) {
        code_.push_back({op, arg, value});
        using Op = Expression::Op;
        if (op == Op::Const || op == Op::Arg) {
            ++height_;
        } else if (op == Op::Neg || op == Op::Not ||
                   (op >= Op::Sin && op <= Op::Ceil)) {
            // unary: height unchanged
        } else {
            --height_;
        }
        if (height_ > maxHeight_) {
            maxHeight_ = height_;
            if (maxHeight_ > Expression::kMaxStack)
                fail(pos_, "expression too complex (needs more than " +
                               std::to_string(Expression::kMaxStack) + " stack values)");
        }
    }

    void parseOr() {
        parseAnd();
        while (accept("||")) {
            parseAnd();
            emit(Expression::Op::Or);
        }
    }
    void parseAnd() {
        parseEquality();
        while (accept("&&")) {
            parseEquality();
            emit(Expression::Op::And);
        }
    }
    void parseEquality() {
        parseRelational();
        for (;;) {
            if (accept("==")) {
                parseRelational();
                emit(Expression::Op::Eq);
            } else if (accept("!=")) {
                parseRelational();
                emit(Expression::Op::Ne);
            } else {
                return;
            }
        }
    }
    void parseRelational() {
        parseAdditive();
        for (;;) {
            Expression::Op op;
            if (accept("<=")) op = Expression::Op::Le;
            else if (accept(">=")) op = Expression::Op::Ge;
            else if (accept("<")) op = Expression::Op::Lt;
            else if (accept(">")) op = Expression::Op::Gt;
            else return;
            parseAdditive();
            emit(op);
        }
    }
    void parseAdditive() {
        parseMultiplicative();
        for (;;) {
            skipSpace();
            // "->" ends a rule's left side; it is never a minus.
            if (line_.substr(pos_, 2) == "->") return;
            if (accept("+")) {
                parseMultiplicative();
                emit(Expression::Op::Add);
            } else if (accept("-")) {
                parseMultiplicative();
                emit(Expression::Op::Sub);
            } else {
                return;
            }
        }
    }
    void parseMultiplicative() {
        parseUnary();
        for (;;) {
            if (accept("*")) {
                parseUnary();
                emit(Expression::Op::Mul);
            } else if (accept("/")) {
                parseUnary();
                emit(Expression::Op::Div);
            } else {
                return;
            }
        }
    }
    // Every recursion of the expression grammar passes here, so this bounds it.
    void parseUnary() {
        if (++depth_ > Expression::kMaxDepth)
            fail(pos_, "expression nested too deeply (more than " +
                           std::to_string(Expression::kMaxDepth) + " levels)");
        skipSpace();
        if (line_.substr(pos_, 2) != "!=" && accept("!")) {
            parseUnary();
            emit(Expression::Op::Not);
        } else if (accept("-")) {
            parseUnary();
            emit(Expression::Op::Neg);
        } else if (accept("+")) {
            parseUnary();
        } else {
            parsePrimary();
            if (accept("^")) {
                parseUnary(); // right-associative; the exponent may carry a sign
                emit(Expression::Op::Pow);
            }
        }
        --depth_;
    }
    void parsePrimary() {
        skipSpace();
        const std::size_t start = pos_;
        const char c = pos_ < line_.size() ? line_[pos_] : '\0';
        if (c == '(') {
            ++pos_;
            parseOr();
            if (!accept(")")) fail(start, "unbalanced '(' in expression");
            return;
        }
        if (isDigit(c) || (c == '.' && pos_ + 1 < line_.size() && isDigit(line_[pos_ + 1]))) {
            emit(Expression::Op::Const, 0, number());
            return;
        }
        if (!isIdentStart(c)) {
            if (c == '\0' || c == ',' || c == ')')
                fail(start, "expected a value in expression");
            fail(start, std::string("unexpected '") + c + "' in expression");
        }
        const std::string name = identifier();
        if (peek() == '(') {
            const FunctionInfo* fn = nullptr;
            for (const auto& f : kFunctions)
                if (f.name == name) fn = &f;
            if (!fn) fail(start, "unknown function '" + name + "'");
            accept("(");
            int count = 0;
            if (peek() != ')') {
                do {
                    parseOr();
                    ++count;
                } while (accept(","));
            }
            if (!accept(")")) fail(start, "unbalanced '(' in call of " + name);
            if (count != fn->arity)
                fail(start, name + " takes " + std::to_string(fn->arity) + " argument" +
                                (fn->arity == 1 ? "" : "s") + ", not " + std::to_string(count));
            emit(fn->op);
            return;
        }
        if (scope_->formals) {
            if (auto it = scope_->formals->find(name); it != scope_->formals->end()) {
                emit(Expression::Op::Arg, static_cast<std::uint32_t>(it->second));
                return;
            }
        }
        if (auto it = scope_->constants->find(name); it != scope_->constants->end()) {
            emit(Expression::Op::Const, 0, it->second);
            return;
        }
        if (name == "PI") {
            emit(Expression::Op::Const, 0, 3.14159265358979323846);
            return;
        }
        if (scope_->constantOnlyReason) fail(start, "unknown identifier '" + name + "' (" +
                                                        scope_->constantOnlyReason + ")");
        fail(start, "unknown identifier '" + name + "'");
    }

    const std::string& source_;
    int lineNo_;
    std::string_view line_;
    std::size_t pos_;

    const Scope* scope_ = nullptr;
    std::vector<Expression::Instr> code_;
    int height_ = 0, maxHeight_ = 0, depth_ = 0;
};

struct ArityRecord {
    int arity;
    SourceLocation at;
};

class GrammarParser {
public:
    GrammarParser(std::string sourceName, const std::map<std::string, double>& overrides)
        : overrides_(overrides) {
        g_.sourceName = std::move(sourceName);
    }

    Grammar parse(std::string_view text) {
        int lineNo = 0;
        std::size_t begin = 0;
        while (begin <= text.size()) {
            std::size_t end = text.find('\n', begin);
            if (end == std::string_view::npos) end = text.size();
            ++lineNo;
            parseLine(lineNo, text.substr(begin, end - begin));
            begin = end + 1;
        }
        finish();
        return std::move(g_);
    }

private:
    void parseLine(int lineNo, std::string_view raw) {
        // Directive: '#' then a letter, first on the line. Any other '#' starts a comment.
        std::size_t first = 0;
        while (first < raw.size() && isSpace(raw[first])) ++first;
        const bool directive =
            first + 1 < raw.size() && raw[first] == '#' && isLetter(raw[first + 1]);
        std::size_t hash = raw.find('#', directive ? first + 1 : 0);
        std::string_view line = raw.substr(0, hash);
        LineParser p(g_.sourceName, lineNo, line, first);
        if (p.atEnd()) return;
        if (directive) {
            parseDirective(p);
            return;
        }
        if (line.find("->") != std::string_view::npos) {
            parseRule(p);
            return;
        }
        // key: value
        const std::size_t keyPos = p.pos();
        std::string key = p.identifier();
        if (!p.accept(":"))
            p.fail(keyPos, "expected 'axiom:', 'steps:', a #directive or a rule 'pred -> successor'");
        if (key == "axiom" || key == "w") {
            if (!g_.axiomSymbols.empty() || axiomSeen_)
                p.fail(keyPos, "second axiom (the first is at line " +
                                   std::to_string(axiomLine_) + ")");
            axiomSeen_ = true;
            axiomLine_ = lineNo;
            parseAxiom(p);
        } else if (key == "steps") {
            Scope scope{nullptr, &g_.constants, "steps must be a constant"};
            p.skipSpace();
            const std::size_t at = p.pos();
            const double v = p.expression(scope).evaluate({});
            if (!p.atEnd()) p.fail(p.pos(), "unexpected text after steps");
            if (v != std::floor(v) || v < 0 || v > 1e6)
                p.fail(at, "steps must be a whole number in [0, 1000000], not " + formatNumber(v));
            g_.steps = static_cast<int>(v);
        } else {
            p.fail(keyPos, "unknown key '" + key + "' (expected axiom, w or steps)");
        }
    }

    void parseDirective(LineParser& p) {
        const std::size_t at = p.pos();
        p.accept("#");
        const std::string name = p.identifier();
        if (name == "define") {
            p.skipSpace();
            const std::size_t namePos = p.pos();
            const std::string constName = p.identifier();
            if (g_.constants.count(constName))
                p.fail(namePos, "#define " + constName + " twice");
            Scope scope{nullptr, &g_.constants, "a #define may use only earlier #defines"};
            if (p.atEnd()) p.fail(p.pos(), "#define " + constName + " has no value");
            double v = p.expression(scope).evaluate({});
            if (!p.atEnd()) p.fail(p.pos(), "unexpected text after #define value");
            if (auto it = overrides_.find(constName); it != overrides_.end()) {
                v = it->second;
                usedOverrides_.insert(constName);
            }
            g_.constants[constName] = v;
        } else if (name == "ignore") {
            p.accept(":");
            while (!p.atEnd()) {
                const SymbolId id = symbol(p.moduleName());
                if (p.peek() == '(') p.fail(p.pos(), "#ignore takes symbols without parameters");
                ignored_.push_back(id);
            }
        } else if (name == "strict") {
            if (!p.atEnd()) p.fail(p.pos(), "unexpected text after #strict");
            strict_ = true;
        } else if (name == "symbols") {
            p.accept(":");
            while (!p.atEnd()) {
                declared_.insert(symbol(p.moduleName()));
                if (p.peek() == '(') p.fail(p.pos(), "#symbols takes symbols without parameters");
            }
        } else {
            p.fail(at, "unknown directive '#" + name +
                           "' (expected #define, #ignore, #strict or #symbols)");
        }
    }

    SymbolId symbol(const std::string& name) {
        auto [it, inserted] = g_.symbolIds.try_emplace(name, SymbolId(g_.symbols.size()));
        if (inserted) {
            g_.symbols.push_back(name);
            arity_.push_back({-1, {}});
        }
        return it->second;
    }

    // Every symbol has one parameter count everywhere (turtle symbols: 0 or 1).
    void checkArity(LineParser& p, std::size_t pos, SymbolId id, int arity) {
        const std::string& name = g_.symbols[id];
        if (name == "[" || name == "]" || name == "$" || name == "%") {
            if (arity != 0) p.fail(pos, "'" + name + "' takes no parameters");
            return;
        }
        if (isTurtleSymbol(name)) {
            if (arity > 1)
                p.fail(pos, "'" + name + "' takes at most 1 parameter, not " +
                                std::to_string(arity));
            return;
        }
        ArityRecord& rec = arity_[id];
        if (rec.arity < 0) {
            rec = {arity, p.at(pos)};
        } else if (rec.arity != arity) {
            p.fail(pos, "wrong parameter count: '" + name + "' has " + std::to_string(arity) +
                            " parameter" + (arity == 1 ? "" : "s") + " here but " +
                            std::to_string(rec.arity) + " at " + std::to_string(rec.at.line) +
                            ":" + std::to_string(rec.at.column));
        }
    }

    void checkBalance(LineParser& p, const std::vector<std::pair<std::string, std::size_t>>& mods) {
        std::vector<std::size_t> open;
        for (const auto& [name, pos] : mods) {
            if (name == "[") open.push_back(pos);
            if (name == "]") {
                if (open.empty()) p.fail(pos, "unbalanced ']'");
                open.pop_back();
            }
        }
        if (!open.empty()) p.fail(open.back(), "unbalanced '[' (never closed)");
    }

    // Successor or axiom modules with expression parameters.
    std::vector<SuccessorModule> parseModules(LineParser& p, const Scope& scope) {
        std::vector<SuccessorModule> out;
        std::vector<std::pair<std::string, std::size_t>> names;
        while (!p.atEnd()) {
            const std::size_t at = p.pos();
            std::string name = p.moduleName();
            SuccessorModule m;
            m.symbol = symbol(name);
            m.at = p.at(at);
            if (p.peek() == '(') {
                const std::size_t open = p.pos();
                p.accept("(");
                if (p.peek() == ')') p.fail(open, "empty parameter list '()'");
                do {
                    m.params.push_back(p.expression(scope));
                } while (p.accept(","));
                if (!p.accept(")")) {
                    if (p.atEnd()) p.fail(open, "unbalanced '(' (never closed)");
                    p.fail(p.pos(), "expected ',' or ')' in parameter list");
                }
            }
            checkArity(p, at, m.symbol, static_cast<int>(m.params.size()));
            uses_.push_back({m.symbol, m.at});
            names.emplace_back(std::move(name), at);
            out.push_back(std::move(m));
        }
        checkBalance(p, names);
        return out;
    }

    void parseAxiom(LineParser& p) {
        Scope scope{nullptr, &g_.constants, "axiom parameters must be constants"};
        for (SuccessorModule& m : parseModules(p, scope)) {
            g_.axiomSymbols.push_back(m.symbol);
            std::vector<double> params;
            for (const Expression& e : m.params) params.push_back(e.evaluate({}));
            g_.axiomParams.push_back(std::move(params));
        }
    }

    // [left <] pred [> right] [: condition] -> [(probability)] successor
    void parseRule(LineParser& p) {
        const std::size_t ruleStart = p.pos();
        const std::size_t arrow = p.line().find("->");
        std::map<std::string, int> formals;
        std::vector<PatternModule> before, left, right;
        std::vector<std::size_t> beforePos;
        int section = 0; // 0: before '<' or pred, 1: after '<', 2: after '>'
        bool sawLeft = false, sawRight = false;
        std::vector<PatternModule> afterLeft;
        std::vector<std::size_t> afterLeftPos;
        int formalCount = 0;
        for (;;) {
            p.skipSpace();
            if (p.pos() >= arrow) break;
            const char c = p.peek();
            if (c == ':') break;
            const std::size_t at = p.pos();
            if (c == '<') {
                if (sawLeft || sawRight) p.fail(at, "unexpected '<' in predecessor");
                sawLeft = true;
                section = 1;
                p.accept("<");
                continue;
            }
            if (c == '>') {
                if (sawRight) p.fail(at, "second '>' in predecessor");
                sawRight = true;
                section = 2;
                p.accept(">");
                continue;
            }
            PatternModule m;
            const std::string name = p.moduleName();
            if (name == "[" || name == "]")
                p.fail(at, sawLeft || sawRight ? "brackets in a context are not supported"
                                               : "'" + name + "' cannot be rewritten");
            m.symbol = symbol(name);
            if (p.peek() == '(') {
                const std::size_t open = p.pos();
                p.accept("(");
                do {
                    p.skipSpace();
                    const std::size_t namePos = p.pos();
                    if (!isIdentStart(p.peek()))
                        p.fail(namePos, "a predecessor's parameters are names, e.g. A(x, y)");
                    std::string formal = p.identifier();
                    if (!formals.emplace(formal, formalCount).second)
                        p.fail(namePos, "parameter '" + formal + "' named twice");
                    ++formalCount;
                    ++m.arity;
                } while (p.accept(","));
                if (!p.accept(")")) {
                    if (p.pos() >= arrow) p.fail(open, "unbalanced '(' (never closed)");
                    p.fail(p.pos(), "expected ',' or ')' in parameter list");
                }
            }
            checkArity(p, at, m.symbol, m.arity);
            if (section == 0) {
                before.push_back(m);
                beforePos.push_back(at);
            } else if (section == 1) {
                afterLeft.push_back(m);
                afterLeftPos.push_back(at);
            } else {
                right.push_back(m);
            }
        }
        // Which modules are the predecessor: the one between '<' and '>' (or the line's).
        std::vector<PatternModule> predList;
        std::vector<std::size_t> predPos;
        if (sawLeft) {
            left = before;
            predList = afterLeft;
            predPos = afterLeftPos;
        } else {
            predList = before;
            predPos = beforePos;
        }
        if (predList.size() != 1)
            p.fail(predList.empty() ? ruleStart : predPos[1],
                   predList.empty() ? "rule has no predecessor"
                                    : "a predecessor is one module (use '<' and '>' for contexts)");
        if (sawLeft && left.empty()) p.fail(ruleStart, "empty left context before '<'");
        if (sawRight && right.empty()) p.fail(p.pos(), "empty right context after '>'");

        Production prod;
        prod.leftContext = left;
        prod.predecessor = predList[0];
        prod.rightContext = right;
        prod.at = p.at(predPos[0]);
        // Formals are numbered in pattern order, left context first: renumbering is not
        // needed because parsing met them in that order.
        prod.formalCount = formalCount;
        Scope scope{&formals, &g_.constants, nullptr};

        std::string conditionText;
        if (p.accept(":")) {
            p.skipSpace();
            const std::size_t condPos = p.pos();
            if (p.pos() >= arrow || p.line().substr(p.pos(), 2) == "->")
                p.fail(condPos, "empty condition after ':'");
            prod.condition = p.expression(scope);
            conditionText = p.trimmed(condPos, p.pos());
            p.skipSpace();
            if (p.pos() != arrow) p.fail(p.pos(), "unexpected text in condition");
        }
        p.setPos(arrow + 2);

        Successor succ;
        succ.at = p.at(arrow);
        bool hasProbability = false;
        if (p.peek() == '(') {
            const std::size_t probPos = p.pos();
            p.accept("(");
            Scope probScope{nullptr, &g_.constants, "probabilities must be constants"};
            succ.probability = p.expression(probScope).evaluate({});
            if (!p.accept(")")) p.fail(probPos, "unbalanced '(' in probability");
            if (!(succ.probability > 0.0 && succ.probability <= 1.0))
                p.fail(probPos + 1, "probability must be in (0, 1], not " +
                                        formatNumber(succ.probability));
            hasProbability = true;
        }
        succ.modules = parseModules(p, scope);

        // Group with an earlier rule of the same predecessor, contexts and condition.
        std::string key = g_.symbols[prod.predecessor.symbol] + "/" +
                          std::to_string(prod.predecessor.arity) + "|";
        for (const auto& m : left) key += g_.symbols[m.symbol] + "/" + std::to_string(m.arity) + " ";
        key += "|";
        for (const auto& m : right) key += g_.symbols[m.symbol] + "/" + std::to_string(m.arity) + " ";
        key += "|";
        for (char ch : conditionText)
            if (!isSpace(ch)) key += ch;
        if (auto it = groups_.find(key); it != groups_.end()) {
            Production& existing = g_.productions[it->second];
            if (!existing.stochastic || !hasProbability)
                p.fail(predPos[0], "rule for the same predecessor and condition as line " +
                                       std::to_string(existing.at.line) +
                                       (existing.stochastic || hasProbability
                                            ? " (stochastic alternatives all need a (probability))"
                                            : " (it could never apply)"));
            existing.successors.push_back(std::move(succ));
            return;
        }
        prod.stochastic = hasProbability;
        prod.successors.push_back(std::move(succ));
        if (!left.empty() || !right.empty()) g_.hasContextRules = true;
        groups_.emplace(key, g_.productions.size());
        g_.productions.push_back(std::move(prod));
    }

    void finish() {
        const std::string& src = g_.sourceName;
        if (!axiomSeen_) throw InputError(src, "no axiom (add a line 'axiom: ...')");
        for (const auto& [name, value] : overrides_) {
            (void)value;
            if (!usedOverrides_.count(name))
                throw InputError(src + ": " + name, "the grammar has no #define " + name);
        }
        for (const Production& prod : g_.productions) {
            if (!prod.stochastic) continue;
            double sum = 0.0;
            for (const Successor& s : prod.successors) sum += s.probability;
            if (std::fabs(sum - 1.0) > 1e-9)
                throw InputError(src + ":" + std::to_string(prod.at.line) + ":" +
                                     std::to_string(prod.at.column),
                                 "probabilities of the rules for '" +
                                     g_.symbols[prod.predecessor.symbol] + "' sum to " +
                                     formatNumber(sum) + ", not 1");
        }
        g_.productionsBySymbol.assign(g_.symbols.size(), {});
        for (std::size_t i = 0; i < g_.productions.size(); ++i)
            g_.productionsBySymbol[g_.productions[i].predecessor.symbol].push_back(i);
        g_.ignoredInContext.assign(g_.symbols.size(), false);
        for (SymbolId id : ignored_) g_.ignoredInContext[id] = true;
        if (strict_) {
            for (const auto& [id, at] : uses_) {
                const std::string& name = g_.symbols[id];
                if (isTurtleSymbol(name) || declared_.count(id) ||
                    !g_.productionsBySymbol[id].empty())
                    continue;
                throw InputError(src + ":" + std::to_string(at.line) + ":" +
                                     std::to_string(at.column),
                                 "unknown symbol '" + name +
                                     "' (#strict: it has no rule and is not in #symbols)");
            }
        }
    }

    Grammar g_;
    const std::map<std::string, double>& overrides_;
    std::set<std::string> usedOverrides_;
    std::vector<ArityRecord> arity_;
    std::map<std::string, std::size_t> groups_;
    std::vector<std::pair<SymbolId, SourceLocation>> uses_;
    std::vector<SymbolId> ignored_;
    std::set<SymbolId> declared_;
    bool strict_ = false;
    bool axiomSeen_ = false;
    int axiomLine_ = 0;
};

} // namespace

ModuleString Grammar::axiom() const {
    ModuleString out;
    out.reserve(axiomSymbols.size());
    for (std::size_t i = 0; i < axiomSymbols.size(); ++i)
        out.push_back({symbols[axiomSymbols[i]], axiomParams[i]});
    return out;
}

double Grammar::constant(const std::string& name) const {
    auto it = constants.find(name);
    if (it == constants.end()) throw InputError(sourceName + ": " + name, "no #define " + name);
    return it->second;
}

Grammar parseGrammar(std::string_view text, std::string sourceName,
                     const std::map<std::string, double>& overrides) {
    return GrammarParser(std::move(sourceName), overrides).parse(text);
}

Grammar loadGrammar(const std::filesystem::path& file,
                    const std::map<std::string, double>& overrides) {
    constexpr std::uintmax_t kMaxBytes = 16u << 20;
    std::error_code ec;
    const auto size = std::filesystem::file_size(file, ec);
    if (ec) throw InputError(file.string(), "cannot read grammar file: " + ec.message());
    if (size > kMaxBytes)
        throw InputError(file.string(), "grammar file is " + std::to_string(size) +
                                            " bytes, more than the limit of 16 MiB");
    std::ifstream in(file, std::ios::binary);
    if (!in) throw InputError(file.string(), "cannot open grammar file");
    std::ostringstream text;
    text << in.rdbuf();
    return parseGrammar(text.str(), file.string(), overrides);
}

ModuleString parseModuleString(std::string_view text, std::string sourceName) {
    // A grammar whose axiom is the text, parsed by the same code as grammar files; the
    // lines are joined so that columns refer to the text itself.
    if (text.find('\n') != std::string_view::npos || text.find('#') != std::string_view::npos)
        throw InputError(sourceName, "a module string is one line without '#'");
    std::map<std::string, double> noConstants;
    LineParser p(sourceName, 1, text, 0);
    ModuleString out;
    std::vector<std::size_t> open;
    Scope scope{nullptr, &noConstants, "a module string holds numbers only"};
    while (!p.atEnd()) {
        const std::size_t at = p.pos();
        Module m{p.moduleName(), {}};
        if (m.symbol == "[") open.push_back(at);
        if (m.symbol == "]") {
            if (open.empty()) p.fail(at, "unbalanced ']'");
            open.pop_back();
        }
        if (p.peek() == '(') {
            const std::size_t paren = p.pos();
            p.accept("(");
            do {
                m.params.push_back(p.expression(scope).evaluate({}));
            } while (p.accept(","));
            if (!p.accept(")")) p.fail(paren, "unbalanced '(' (never closed)");
        }
        out.push_back(std::move(m));
    }
    if (!open.empty()) p.fail(open.back(), "unbalanced '[' (never closed)");
    return out;
}

} // namespace conifer::lsystem
