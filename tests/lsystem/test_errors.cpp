// Malformed grammars: each file of tests/bad-input/grammars/ must be an InputError naming
// file:line:column and the reason. CPU only.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>

#include "core/error.hpp"
#include "lsystem/derive.hpp"
#include "lsystem/grammar.hpp"

using namespace conifer::lsystem;
namespace fs = std::filesystem;

namespace {

const fs::path kBadDir = fs::path(CONIFER_SOURCE_DIR) / "tests/bad-input/grammars";

struct BadCase {
    const char* file;  // in tests/bad-input/grammars/, without .lsys
    const char* where; // after the file name: ":line:col", or "" for the whole file
    const char* reason; // a substring of the reason
};

const BadCase kCases[] = {
    {"unbalanced_bracket_open", ":2:9", "unbalanced '['"},
    {"unbalanced_bracket_close", ":3:7", "unbalanced ']'"},
    {"unbalanced_paren", ":2:9", "unbalanced '('"},
    {"unbalanced_paren_expression", ":3:10", "unbalanced '('"},
    {"unbalanced_paren_close", ":2:9", "unbalanced ')'"},
    {"unknown_symbol", ":2:9", "unknown symbol '?'"},
    {"strict_unknown_symbol", ":5:8", "unknown symbol 'C'"},
    {"bad_number", ":2:10", "bad number '1.2.3'"},
    {"bad_number_exponent", ":2:10", "exponent has no digits"},
    {"bad_number_range", ":2:10", "out of range"},
    {"probabilities_sum", ":3:1", "sum to 0.8, not 1"},
    {"probability_range", ":3:7", "probability must be in (0, 1]"},
    {"probability_mixed", ":4:1", "stochastic alternatives all need a (probability)"},
    {"duplicate_rule", ":4:1", "could never apply"},
    {"unknown_identifier", ":3:15", "unknown identifier 'y'"},
    {"unknown_function", ":3:11", "unknown function 'foo'"},
    {"function_arity", ":3:11", "min takes 2 arguments, not 1"},
    {"wrong_param_count", ":3:1", "wrong parameter count: 'A' has 1 parameter here but 2 at 2:8"},
    {"turtle_param_count", ":2:8", "'F' takes at most 1 parameter, not 2"},
    {"bracket_params", ":2:9", "'[' takes no parameters"},
    {"roll_horizontal_params", ":2:10", "'$' takes no parameters"},
    {"cut_params", ":2:14", "'%' takes no parameters"},
    {"expression_too_deep", ":2:74", "nested too deeply"},
    {"no_axiom", "", "no axiom"},
    {"second_axiom", ":3:1", "second axiom"},
    {"unknown_directive", ":2:1", "unknown directive '#defin'"},
    {"define_twice", ":3:9", "#define N twice"},
    {"define_later", ":2:16", "unknown identifier 'B2' (a #define may use only earlier"},
    {"steps_fraction", ":3:8", "whole number"},
    {"empty_condition", ":3:8", "empty condition"},
    {"two_module_predecessor", ":3:2", "a predecessor is one module"},
    {"constant_division_by_zero", ":2:10", "evaluates to inf"},
    {"duplicate_formal", ":3:6", "parameter 'x' named twice"},
    {"unknown_key", ":2:1", "unknown key 'axoim'"},
    {"rewrite_bracket", ":3:1", "'[' cannot be rewritten"},
    {"probability_parameter", ":3:10", "probabilities must be constants"},
    {"empty_params", ":2:9", "empty parameter list"},
};

} // namespace

TEST(LsystemErrors, EachBadGrammarNamesLineColumnAndReason) {
    for (const BadCase& c : kCases) {
        const fs::path file = kBadDir / (std::string(c.file) + ".lsys");
        ASSERT_TRUE(fs::exists(file)) << file;
        try {
            loadGrammar(file);
            ADD_FAILURE() << c.file << ": no error";
        } catch (const conifer::InputError& e) {
            EXPECT_EQ(e.where(), file.string() + c.where) << c.file << ": " << e.what();
            EXPECT_NE(e.reason().find(c.reason), std::string::npos)
                << c.file << ": reason was '" << e.reason() << "'";
        }
    }
}

// Every file of the folder is an error, with a first-line comment saying why, and every
// file is in the table above (so that none goes unchecked).
TEST(LsystemErrors, EveryFileInBadInputFails) {
    std::set<std::string> listed;
    for (const BadCase& c : kCases) listed.insert(c.file);
    int files = 0;
    for (const auto& entry : fs::directory_iterator(kBadDir)) {
        if (entry.path().extension() != ".lsys") continue;
        ++files;
        EXPECT_TRUE(listed.count(entry.path().stem().string())) << entry.path() << " not in table";
        std::ifstream in(entry.path());
        std::string first;
        std::getline(in, first);
        EXPECT_EQ(first.rfind("# bad: ", 0), 0u) << entry.path();
        EXPECT_THROW(loadGrammar(entry.path()), conifer::InputError) << entry.path();
    }
    EXPECT_EQ(files, static_cast<int>(std::size(kCases)));
}

TEST(LsystemErrors, MissingFileIsInputError) {
    try {
        loadGrammar(kBadDir / "does_not_exist.lsys");
        FAIL();
    } catch (const conifer::InputError& e) {
        EXPECT_NE(e.reason().find("cannot read grammar file"), std::string::npos);
    }
}

// Runtime errors of the derivation name the successor's line:col and the step.
TEST(LsystemErrors, NonFiniteParameterAtDerivation) {
    const Grammar g = parseGrammar("axiom: A(1e300)\nA(x) -> A(x * 1e10)\n", "grow.lsys");
    try {
        derive(g, 3, 0);
        FAIL();
    } catch (const conifer::InputError& e) {
        EXPECT_EQ(e.where(), "grow.lsys:2:9");
        EXPECT_NE(e.reason().find("evaluates to inf at derivation step 1"), std::string::npos)
            << e.reason();
    }
}
