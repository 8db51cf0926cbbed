#pragma once
// The fuzz targets of conifer's parsers: one entry function per target, shared by the
// libFuzzer executables (fuzz_main.cpp, built with -DCONIFER_FUZZ=ON) and by the regression
// test (test_fuzz_regressions.cpp) that replays every saved input in the normal build.
//
// Each entry takes arbitrary bytes. Rejecting them with conifer::InputError is the expected,
// correct outcome; anything else that escapes (another exception, a sanitizer report, a
// crash, a hang) is a finding. Properties the parser promises are checked too, and a broken
// one throws PropertyViolated, which is not an InputError, so it escapes as a finding.
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "lsystem/derive.hpp"

namespace conifer::fuzz {

class PropertyViolated : public std::logic_error {
public:
    using std::logic_error::logic_error;
};

enum class Outcome { Accepted, Rejected }; // Rejected: an InputError, as documented

// Limits small enough that one input runs in milliseconds, yet large enough that the
// derivation and the turtle do real work (several steps, nested branches).
lsystem::DeriveLimits fuzzDeriveLimits();

// Scene JSON through parseScene (the strict validator), with baseDir a temporary directory
// holding a grammar "pine.lsys"; every prototype that parses is then loaded with its
// #define overrides and derived under fuzzDeriveLimits().
Outcome sceneOneInput(const std::uint8_t* data, std::size_t size);
// A grammar file through parseGrammar.
Outcome grammarOneInput(const std::uint8_t* data, std::size_t size);
// parseGrammar, then derive under fuzzDeriveLimits() with a seed taken from the input:
// the result must respect every limit and contain balanced brackets.
Outcome deriveOneInput(const std::uint8_t* data, std::size_t size);
// parseModuleString; when every parameter is finite, toString() must read back exactly.
Outcome moduleStringOneInput(const std::uint8_t* data, std::size_t size);
// parseModuleString, then the turtle (forest::interpretTree) with small limits: the tree
// must stay within them, and its geometry must be finite.
Outcome turtleOneInput(const std::uint8_t* data, std::size_t size);

struct Target {
    const char* name; // also the folder of corpus/ and regressions/
    Outcome (*oneInput)(const std::uint8_t*, std::size_t);
};
const std::vector<Target>& targets();

} // namespace conifer::fuzz
