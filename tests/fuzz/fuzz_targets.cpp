// The fuzz targets (see fuzz_targets.hpp). Each one feeds the bytes to the very function the
// application calls, treats InputError as the correct answer to bad input, and checks the
// properties the parser documents, so that a wrong answer is found as well as a crash.
#include "fuzz_targets.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <system_error>
#include <unistd.h>

#include "core/error.hpp"
#include "forest/tree.hpp"
#include "lsystem/grammar.hpp"
#include "scene/scene.hpp"

namespace conifer::fuzz {

namespace fs = std::filesystem;

namespace {

std::string_view asText(const std::uint8_t* data, std::size_t size) {
    return {reinterpret_cast<const char*>(data), size};
}

// FNV-1a 64 of the input: a seed that follows the bytes, so a saved input replays exactly.
std::uint64_t seedOf(std::string_view bytes) {
    std::uint64_t h = 0xCBF29CE484222325ull;
    for (unsigned char c : bytes) h = (h ^ c) * 0x100000001B3ull;
    return h;
}

void require(bool ok, const std::string& what) {
    if (!ok) throw PropertyViolated(what);
}

// Checks a derived or parsed string against limits: module and parameter counts, bracket
// depth and balance.
void checkModuleString(const lsystem::ModuleString& s, const lsystem::DeriveLimits& limits) {
    require(s.size() <= limits.maxModules, "derived " + std::to_string(s.size()) +
                                               " modules, over the limit " +
                                               std::to_string(limits.maxModules));
    std::size_t params = 0;
    int depth = 0;
    for (const lsystem::Module& m : s) {
        params += m.params.size();
        for (double v : m.params) require(std::isfinite(v), "a derived parameter is not finite");
        if (m.symbol == "[") require(++depth <= limits.maxDepth, "bracket depth over the limit");
        if (m.symbol == "]") require(--depth >= 0, "a ']' closes nothing");
    }
    require(params <= limits.maxParameters, "derived parameters over the limit");
    require(depth == 0, "a '[' is never closed");
}

// A scratch directory beside the fuzzed scene, holding a valid grammar "pine.lsys" that a
// prototype may name; removed at exit.
class ScratchDir {
public:
    ScratchDir() {
        path_ = fs::temp_directory_path() / ("conifer-fuzz-" + std::to_string(::getpid()));
        fs::create_directories(path_);
        fs::copy_file(scene::defaultAssetsRoot() / "grammars" / "simple_pine.lsys",
                      path_ / "pine.lsys", fs::copy_options::overwrite_existing);
    }
    ~ScratchDir() {
        std::error_code ec;
        fs::remove_all(path_, ec);
    }
    const fs::path& path() const { return path_; }

private:
    fs::path path_;
};

} // namespace

lsystem::DeriveLimits fuzzDeriveLimits() {
    lsystem::DeriveLimits l;
    l.maxModules = 4000;
    l.maxParameters = 12000;
    l.maxDepth = 64;
    l.maxSteps = 64;
    return l;
}

Outcome sceneOneInput(const std::uint8_t* data, std::size_t size) {
    static const ScratchDir dir;
    try {
        const scene::Scene s = scene::parseScene(std::string(asText(data, size)), "fuzz.json",
                                                 dir.path());
        // What the validator promises the renderer.
        require(s.image.width >= 1 && s.image.height >= 1, "image size not validated");
        require(std::isfinite(s.camera.fovDegrees) && s.camera.farWorld > s.camera.nearWorld,
                "camera not validated");
        for (const scene::SunLight& sun : s.lights.suns)
            require(std::isfinite(sun.dirToLight.x) && std::isfinite(sun.dirToLight.y) &&
                        std::isfinite(sun.dirToLight.z),
                    "sun direction not finite");
        for (const scene::TreePrototype& p : s.prototypes) {
            const lsystem::Grammar g = lsystem::loadGrammar(p.grammar, p.defines);
            const lsystem::DeriveLimits limits = fuzzDeriveLimits();
            checkModuleString(lsystem::derive(g, p.steps, s.seed, limits), limits);
        }
        return Outcome::Accepted;
    } catch (const InputError&) {
        return Outcome::Rejected;
    }
}

Outcome grammarOneInput(const std::uint8_t* data, std::size_t size) {
    try {
        const lsystem::Grammar g = lsystem::parseGrammar(asText(data, size), "fuzz.lsys");
        require(g.productionsBySymbol.size() <= g.symbols.size() &&
                    g.ignoredInContext.size() == g.symbols.size() &&
                    g.axiomSymbols.size() == g.axiomParams.size(),
                "grammar tables disagree");
        for (lsystem::SymbolId s : g.axiomSymbols) require(s < g.symbols.size(), "bad symbol id");
        return Outcome::Accepted;
    } catch (const InputError&) {
        return Outcome::Rejected;
    }
}

Outcome deriveOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string_view text = asText(data, size);
    try {
        const lsystem::Grammar g = lsystem::parseGrammar(text, "fuzz.lsys");
        const lsystem::DeriveLimits limits = fuzzDeriveLimits();
        const int steps = g.steps < 0 ? 0 : (g.steps > limits.maxSteps ? limits.maxSteps : g.steps);
        checkModuleString(lsystem::derive(g, steps, seedOf(text), limits), limits);
        return Outcome::Accepted;
    } catch (const InputError&) {
        return Outcome::Rejected;
    }
}

Outcome moduleStringOneInput(const std::uint8_t* data, std::size_t size) {
    try {
        const lsystem::ModuleString s = lsystem::parseModuleString(asText(data, size), "fuzz");
        bool finite = true;
        for (const lsystem::Module& m : s)
            for (double v : m.params) finite = finite && std::isfinite(v);
        if (finite) {
            // toString and parseModuleString are documented as inverses.
            const std::string text = lsystem::toString(s);
            require(lsystem::parseModuleString(text, "fuzz (round trip)") == s,
                    "toString does not read back: " + text.substr(0, 200));
        }
        return Outcome::Accepted;
    } catch (const InputError&) {
        return Outcome::Rejected;
    }
}

Outcome turtleOneInput(const std::uint8_t* data, std::size_t size) {
    try {
        const lsystem::ModuleString s = lsystem::parseModuleString(asText(data, size), "fuzz");
        forest::TurtleParams params;
        params.sourceName = "fuzz";
        params.limits.maxSegmentsPerTree = 2000;
        params.limits.maxTwigsPerTree = 2000;
        params.limits.maxConesPerTwig = 1000;
        params.limits.maxNeedlesPerTree = 200000;
        params.limits.maxBranchDepth = 64;
        const forest::TreeModel tree = forest::interpretTree(s, params);
        require(std::int64_t(tree.segments.size()) <= params.limits.maxSegmentsPerTree,
                "segments over the limit");
        require(std::int64_t(tree.twigs.size()) <= params.limits.maxTwigsPerTree,
                "twigs over the limit");
        auto finite3 = [](const glm::dvec3& v) {
            return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
        };
        for (const forest::BranchSegment& b : tree.segments)
            require(finite3(b.base) && finite3(b.axis) && std::isfinite(b.lengthWorld) &&
                        b.radiusBaseWorld > 0 && b.radiusTopWorld > 0,
                    "a branch segment is not finite or has a radius <= 0");
        for (const forest::TwigPlacement& t : tree.twigs)
            require(finite3(t.base) && finite3(t.axis) && finite3(t.reference) &&
                        t.coneCount >= 1 && t.coneCount <= params.limits.maxConesPerTwig,
                    "a twig is not finite or has a bad cone count");
        require(finite3(tree.bounds.min) && finite3(tree.bounds.max) &&
                    std::isfinite(tree.sphereRadiusWorld),
                "tree bounds are not finite");
        return Outcome::Accepted;
    } catch (const InputError&) {
        return Outcome::Rejected;
    }
}

const std::vector<Target>& targets() {
    static const std::vector<Target> all{
        {"scene", sceneOneInput},   {"grammar", grammarOneInput},
        {"derive", deriveOneInput}, {"module_string", moduleStringOneInput},
        {"turtle", turtleOneInput},
    };
    return all;
}

} // namespace conifer::fuzz
