// `conifer lsystem FILE`: derives a grammar and prints the string, or module counts as
// JSON, so a grammar can be checked by hand.
#include "app/cli_util.hpp"
#include "lsystem/derive.hpp"
#include "lsystem/grammar.hpp"

#include <iostream>
#include <nlohmann/json.hpp>

namespace conifer::app {

namespace {
struct LsystemOptions {
    std::string file;
    int steps = -1;
    bool count = false;
    long long seed = 1;
    long long maxModules = 5'000'000;
    std::vector<std::string> defines;
};

int runLsystem(const LsystemOptions& o) {
    std::map<std::string, double> overrides;
    for (const std::string& d : o.defines) {
        const auto eq = d.find('=');
        if (eq == std::string::npos || eq == 0) throw InputError("--define", "expected NAME=VALUE, got '" + d + "'");
        try {
            size_t used = 0;
            const std::string value = d.substr(eq + 1);
            overrides[d.substr(0, eq)] = std::stod(value, &used);
            if (used != value.size()) throw std::invalid_argument(value);
        } catch (const std::exception&) {
            throw InputError("--define", "'" + d.substr(eq + 1) + "' is not a number");
        }
    }
    if (o.maxModules < 1 || o.maxModules > 500'000'000) throw InputError("--max-modules", "must be in 1..500000000");
    if (o.seed < 0) throw InputError("--seed", "must be non-negative");
    const lsystem::Grammar grammar = lsystem::loadGrammar(o.file, overrides);
    lsystem::DeriveLimits limits;
    limits.maxModules = static_cast<size_t>(o.maxModules);
    const lsystem::ModuleString s = lsystem::derive(grammar, o.steps, static_cast<std::uint64_t>(o.seed), limits);
    if (o.count) {
        nlohmann::json j = lsystem::countModules(s);
        std::cout << nlohmann::json{{"grammar", o.file}, {"modules", s.size()}, {"counts", j}}.dump(2) << "\n";
    } else {
        std::cout << lsystem::toString(s) << "\n";
    }
    return 0;
}
} // namespace

void addLsystemCommand(CLI::App& app, Action& action) {
    auto o = std::make_shared<LsystemOptions>();
    CLI::App* cmd = app.add_subcommand("lsystem", "Derive an L-system grammar and print the string or module counts");
    cmd->add_option("file", o->file, "Grammar file (.lsys)")->required();
    cmd->add_option("--steps", o->steps, "Derivation steps (default: the grammar's steps:)");
    cmd->add_flag("--count", o->count, "Print module counts as JSON instead of the string");
    cmd->add_option("--seed", o->seed, "Seed of the stochastic rules")->capture_default_str();
    cmd->add_option("--max-modules", o->maxModules, "Stop with an error beyond this many modules")->capture_default_str();
    cmd->add_option("-D,--define", o->defines, "Override a #define constant: NAME=VALUE (repeatable)");
    cmd->callback([&action, o] { action = [o] { return runLsystem(*o); }; });
}

} // namespace conifer::app
