// `conifer probe needle|cone|twig`: evaluates the analytic shaders of glsl/lib/ (the very GLSL
// the renderer runs, through gl::GpuEvaluator and the glsl/probe/*.frag programs) for one input
// given as options, or for many given as CSV rows, and prints JSON or writes CSV. The exact
// definition of every output is in docs/probe.md.
#include "app/cli_util.hpp"
#include "gl/gpu_evaluator.hpp"
#include "gl/shader_library.hpp"
#include "platform/gl_context.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/vec4.hpp>

namespace conifer::app {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr size_t kMaxRows = 4'000'000; // 4 M samples: ~0.3 GB of float textures and results

enum class Level { Needle, Cone, Twig };

// Everything the three probes can take; which fields a level uses is in `fieldsOf`.
struct ProbeOptions {
    Level level = Level::Needle;
    std::map<std::string, std::string> given; // field name -> text, from the command line
    bool linear = false;                      // twig: the seed's linear Eq 19-21
    std::string csv, out;
    std::string backend = "auto";
};

// One sample, checked and normalised.
struct ProbeSample {
    glm::vec3 L{0}, V{0}, axis{0}; // unit
    double shininess = 0, phi = 0, radius = 0, length = 0, pixelArea = 0, needles = 0, spacing = 0;
    int part = 2; // cone: 0 front, 1 back, 2 full
};

// The fields of each level. Vectors are one option ("--L x,y,z") but three CSV columns
// (Lx, Ly, Lz). `optionalSizes` are all given or none.
struct LevelFields {
    std::vector<std::string> vectors, required, optionalSizes;
};
LevelFields fieldsOf(Level level) {
    switch (level) {
    case Level::Needle: return {{"L", "V", "axis"}, {"shininess"}, {"radius", "length", "pixel-area"}};
    case Level::Cone: return {{"L", "V", "axis"}, {"phi", "shininess", "part"}, {"needles", "radius", "length", "pixel-area"}};
    case Level::Twig: return {{"L", "V", "axis"}, {"phi", "needles", "radius", "length", "spacing", "shininess"}, {}};
    }
    return {};
}

// A number that must be finite: the whole token, no trailing text.
double parseNumber(const std::string& where, const std::string& text) {
    const char* begin = text.c_str();
    char* end = nullptr;
    errno = 0;
    const double v = std::strtod(begin, &end);
    if (text.empty() || end == begin || *end != '\0') throw InputError(where, "'" + text + "' is not a number");
    if (!std::isfinite(v) || errno == ERANGE) throw InputError(where, "'" + text + "' is not a finite number");
    return v;
}

double parseInRange(const std::string& where, const std::string& text, double lo, double hi, bool openLo,
                    const std::string& expected) {
    const double v = parseNumber(where, text);
    if (v > hi || v < lo || (openLo && v == lo)) throw InputError(where, "got " + text + ", expected " + expected);
    return v;
}

// phi: radians by default; "45deg" / "45d" / "45°" in degrees, "0.7rad" in radians.
double parseAngle(const std::string& where, const std::string& textIn, bool allowZero) {
    std::string text = textIn;
    double unit = 1.0;
    for (const char* suffix : {"deg", "°", "d", "rad"}) {
        const std::string s = suffix;
        if (text.size() > s.size() && text.compare(text.size() - s.size(), s.size(), s) == 0) {
            unit = (s == "rad") ? 1.0 : kPi / 180.0;
            text.resize(text.size() - s.size());
            break;
        }
    }
    const double phi = parseNumber(where, text) * unit;
    // Written for the user who types "45" meaning degrees: radians are the default, and
    // nothing above pi/2 is a cone angle.
    if (phi < 0 || phi > kPi / 2 + 1e-12 || (!allowZero && phi == 0))
        throw InputError(where, "cone angle '" + textIn + "' outside " + std::string(allowZero ? "[0" : "(0") +
                                    ", pi/2] rad; plain numbers are radians, write e.g. 45deg for degrees");
    return std::min(phi, kPi / 2);
}

glm::vec3 unitVector(const std::string& where, const glm::dvec3& v) {
    const double len = glm::length(v);
    if (!std::isfinite(len)) throw InputError(where, "vector is not finite");
    if (!(len > 1e-30)) throw InputError(where, "zero vector: a direction is needed");
    return glm::vec3(v / len);
}

// Turns text fields into a sample; `where(name)` names the option or the CSV cell.
template <class Where>
ProbeSample makeSample(Level level, const std::map<std::string, std::string>& f, bool withSizes, Where where) {
    ProbeSample s;
    auto text = [&](const std::string& name) -> const std::string& {
        const auto it = f.find(name);
        if (it == f.end()) throw InputError(where(name), "missing value");
        return it->second;
    };
    auto vec = [&](const std::string& name) {
        glm::dvec3 v;
        for (int i = 0; i < 3; ++i) v[i] = parseNumber(where(name + "xyz"[i]), text(name + "xyz"[i]));
        return unitVector(where(name), v);
    };
    s.L = vec("L");
    s.V = vec("V");
    s.axis = vec("axis");
    s.shininess = parseInRange(where("shininess"), text("shininess"), 1, 1e4, false, "a Phong exponent in [1, 10000]");
    const std::string positive = "a positive length (world units)";
    if (level == Level::Needle) {
        if (withSizes) {
            s.radius = parseInRange(where("radius"), text("radius"), 0, 1e6, true, positive);
            s.length = parseInRange(where("length"), text("length"), 0, 1e6, true, positive);
            s.pixelArea = parseInRange(where("pixel-area"), text("pixel-area"), 0, 1e12, true, "a positive area (world units squared)");
        }
    } else if (level == Level::Cone) {
        s.phi = parseAngle(where("phi"), text("phi"), true);
        const std::string& part = text("part");
        if (part == "front") s.part = 0;
        else if (part == "back") s.part = 1;
        else if (part == "full") s.part = 2;
        else throw InputError(where("part"), "got '" + part + "', expected front, back or full");
        if (withSizes) {
            s.needles = parseInRange(where("needles"), text("needles"), 1, 10000, false, "a needle count in 1..10000");
            if (s.needles != std::floor(s.needles)) throw InputError(where("needles"), "got " + text("needles") + ", expected a whole number");
            s.radius = parseInRange(where("radius"), text("radius"), 0, 1e6, true, positive);
            s.length = parseInRange(where("length"), text("length"), 0, 1e6, true, positive);
            s.pixelArea = parseInRange(where("pixel-area"), text("pixel-area"), 0, 1e12, true, "a positive area (world units squared)");
        }
    } else {
        s.phi = parseAngle(where("phi"), text("phi"), false);
        s.needles = parseInRange(where("needles"), text("needles"), 1, 10000, false, "a needle count in 1..10000");
        if (s.needles != std::floor(s.needles)) throw InputError(where("needles"), "got " + text("needles") + ", expected a whole number");
        s.radius = parseInRange(where("radius"), text("radius"), 0, 1e6, true, positive);
        s.length = parseInRange(where("length"), text("length"), 0, 1e6, true, positive);
        s.spacing = parseInRange(where("spacing"), text("spacing"), 0, 1e6, true, positive);
        // The shader's medium needs the twig to be a twig: needles no thicker than the twig.
        if (s.radius >= s.length * std::sin(s.phi))
            throw InputError(where("radius"), "needle radius " + text("radius") + " must be below the twig radius l sin(phi) = " +
                                                  std::to_string(s.length * std::sin(s.phi)));
    }
    return s;
}

// Splits a CSV line at commas and trims blanks (no quoting: every cell is a number or a word).
std::vector<std::string> splitCsv(const std::string& line) {
    std::vector<std::string> cells;
    std::string cell;
    std::istringstream in(line);
    while (std::getline(in, cell, ',')) {
        const auto b = cell.find_first_not_of(" \t\r");
        const auto e = cell.find_last_not_of(" \t\r");
        cells.push_back(b == std::string::npos ? "" : cell.substr(b, e - b + 1));
    }
    if (!line.empty() && line.back() == ',') cells.push_back("");
    return cells;
}

struct Table {
    std::vector<std::string> header;
    std::vector<std::vector<std::string>> rows;
    std::vector<int> lineOfRow; // 1-based file line
};

Table readCsv(const std::string& file) {
    std::ifstream in(file);
    if (!in) throw InputError(file, "cannot open the CSV file");
    Table t;
    std::string line;
    int lineNo = 0;
    while (std::getline(in, line)) {
        ++lineNo;
        if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
        std::vector<std::string> cells = splitCsv(line);
        if (t.header.empty()) {
            t.header = cells;
            std::set<std::string> seen;
            for (size_t c = 0; c < cells.size(); ++c) {
                if (cells[c].empty()) throw InputError(file + ":" + std::to_string(lineNo) + ":" + std::to_string(c + 1), "empty column name in the header");
                if (!seen.insert(cells[c]).second) throw InputError(file + ":" + std::to_string(lineNo) + ":" + std::to_string(c + 1), "column '" + cells[c] + "' appears twice");
            }
            continue;
        }
        if (cells.size() != t.header.size())
            throw InputError(file + ":" + std::to_string(lineNo), std::to_string(cells.size()) + " cells, the header has " +
                                                                     std::to_string(t.header.size()));
        if (t.rows.size() >= kMaxRows) throw InputError(file + ":" + std::to_string(lineNo), "more than 4000000 rows");
        t.rows.push_back(std::move(cells));
        t.lineOfRow.push_back(lineNo);
    }
    if (t.header.empty()) throw InputError(file, "empty CSV file: expected a header row naming the columns");
    return t;
}

// The CSV column names a level accepts: vectors as three columns, the rest by option name.
std::set<std::string> columnNames(const LevelFields& lf) {
    std::set<std::string> names;
    for (const auto& v : lf.vectors)
        for (char c : std::string("xyz")) names.insert(v + c);
    for (const auto& n : lf.required) names.insert(n);
    for (const auto& n : lf.optionalSizes) names.insert(n);
    return names;
}

// The option a field comes from: vector components (Lx, axisz) name their vector.
std::string optionOf(const std::string& name) {
    for (const std::string v : {"L", "V", "axis"})
        if (name.size() == v.size() + 1 && name.compare(0, v.size(), v) == 0 &&
            std::string("xyz").find(name.back()) != std::string::npos)
            return v;
    return name;
}

// Command-line fields, vectors expanded to their components.
std::map<std::string, std::string> expandGiven(const ProbeOptions& o, const LevelFields& lf) {
    std::map<std::string, std::string> f;
    for (const auto& [name, text] : o.given) {
        if (std::find(lf.vectors.begin(), lf.vectors.end(), name) != lf.vectors.end()) {
            const glm::vec3 v = parseVec3("--" + name, text); // checks 3 finite numbers
            (void)v;
            const std::vector<std::string> parts = splitCsv(text);
            for (int i = 0; i < 3; ++i) f[name + "xyz"[i]] = parts[static_cast<size_t>(i)];
        } else {
            f[name] = text;
        }
    }
    return f;
}

struct Results {
    std::vector<std::string> names;        // output columns
    std::vector<std::vector<double>> rows; // per sample
    platform::GlInfo gl;
};

glm::vec4 v4(glm::vec3 v, double w) { return {v.x, v.y, v.z, static_cast<float>(w)}; }

Results evaluate(const ProbeOptions& o, const std::vector<ProbeSample>& samples, bool withSizes) {
    std::string why;
    auto context = platform::createHeadlessContext(platform::parseBackend(o.backend), &why);
    if (!why.empty()) std::cerr << "conifer: note: " << why << "\n";
    gl::ShaderLibrary shaders{gl::defaultGlslRoot()};
    Results r;
    r.gl = context->info();
    const size_t n = samples.size();
    std::vector<std::vector<glm::vec4>> in(4, std::vector<glm::vec4>(n));
    r.rows.assign(n, {});
    if (o.level == Level::Needle) {
        // glsl/probe/needle.frag: in0 (L, n), in1 (V, r), in2 (axis, l), in3 (S_pix).
        for (size_t i = 0; i < n; ++i) {
            const ProbeSample& s = samples[i];
            in[0][i] = v4(s.L, s.shininess);
            in[1][i] = v4(s.V, withSizes ? s.radius : 0.0);
            in[2][i] = v4(s.axis, withSizes ? s.length : 0.0);
            in[3][i] = {static_cast<float>(withSizes ? s.pixelArea : 1.0), 0, 0, 0};
        }
        gl::GpuEvaluator eval{shaders, "probe/needle.frag", 4, 2};
        const auto out = eval.evaluate(in);
        r.names = {"diffuse", "specular"};
        if (withSizes) r.names.insert(r.names.end(), {"projected_area", "opacity"});
        for (size_t i = 0; i < n; ++i) {
            r.rows[i] = {out[0][i].x, out[0][i].z};
            if (withSizes) r.rows[i].insert(r.rows[i].end(), {out[1][i].x, out[1][i].y});
        }
    } else if (o.level == Level::Cone) {
        // glsl/probe/cone.frag: in0 (L, n), in1 (V, phi), in2 (axis, coverage scale).
        for (size_t i = 0; i < n; ++i) {
            const ProbeSample& s = samples[i];
            // N r l / (pi S_pix): the per-unit-l·A integrals to pixel fractions (math-notes).
            const double scale = withSizes ? s.needles * s.radius * s.length / (kPi * s.pixelArea) : 0.0;
            in[0][i] = v4(s.L, s.shininess);
            in[1][i] = v4(s.V, s.phi);
            in[2][i] = v4(s.axis, scale);
        }
        in.resize(3);
        gl::GpuEvaluator eval{shaders, "probe/cone.frag", 3, 4};
        eval.setUniform("uConeNodes", 0); // the renderer's default rule (needleConeHalf)
        const auto out = eval.evaluate(in);
        r.names = {"diffuse", "specular", "opacity"};
        if (withSizes) r.names.insert(r.names.end(), {"composite_diffuse", "composite_specular", "composite_coverage"});
        for (size_t i = 0; i < n; ++i) {
            const int part = samples[i].part;
            const glm::vec4 x = part == 0 ? out[0][i] : part == 1 ? out[1][i] : out[0][i] + out[1][i];
            r.rows[i] = {x.x, x.y, x.z};
            if (withSizes) r.rows[i].insert(r.rows[i].end(), {out[3][i].x, out[3][i].y, out[3][i].z});
        }
    } else {
        // glsl/probe/twig.frag: in0 (L, n), in1 (V, chord; 2 = width average), in2 (axis, phi),
        // in3 (N, r, l, dh).
        for (size_t i = 0; i < n; ++i) {
            const ProbeSample& s = samples[i];
            in[0][i] = v4(s.L, s.shininess);
            in[1][i] = v4(s.V, 2.0);
            in[2][i] = v4(s.axis, s.phi);
            in[3][i] = {static_cast<float>(s.needles), static_cast<float>(s.radius), static_cast<float>(s.length),
                        static_cast<float>(s.spacing)};
        }
        gl::GpuEvaluator eval{shaders, "probe/twig.frag", 4, 2};
        const auto out = eval.evaluate(in);
        r.names = {"opacity", "diffuse", "specular"};
        for (size_t i = 0; i < n; ++i) {
            const glm::vec4 x = o.linear ? out[1][i] : out[0][i];
            r.rows[i] = {x.x, x.y, x.z};
        }
    }
    for (const std::string& e : context->takeErrors()) std::cerr << "conifer: warning: " << e << "\n";
    return r;
}

std::string formatNumber(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.9g", v);
    return buf;
}

const char* levelName(Level l) { return l == Level::Needle ? "needle" : l == Level::Cone ? "cone" : "twig"; }

int runProbe(const ProbeOptions& o) {
    const LevelFields lf = fieldsOf(o.level);
    if (!o.out.empty() && o.csv.empty()) throw InputError("--out", "--out goes with --csv IN (the many-input mode)");
    if (o.level != Level::Twig && o.linear) throw InputError("--linear", "only for `probe twig`");
    std::map<std::string, std::string> defaults = expandGiven(o, lf);
    if (o.level == Level::Cone && !defaults.count("part")) defaults["part"] = "full";

    if (o.csv.empty()) {
        // One sample from the options.
        size_t sizesGiven = 0;
        for (const auto& s : lf.optionalSizes) sizesGiven += defaults.count(s);
        if (sizesGiven != 0 && sizesGiven != lf.optionalSizes.size()) {
            std::string list;
            for (const auto& s : lf.optionalSizes) list += " --" + s;
            throw InputError("--" + lf.optionalSizes[0], "give all of" + list + " or none");
        }
        const bool withSizes = sizesGiven != 0;
        auto where = [](const std::string& name) { return "--" + optionOf(name); };
        const ProbeSample s = makeSample(o.level, defaults, withSizes, where);
        const Results r = evaluate(o, {s}, withSizes);
        nlohmann::ordered_json j;
        j["level"] = levelName(o.level);
        j["L"] = {s.L.x, s.L.y, s.L.z};
        j["V"] = {s.V.x, s.V.y, s.V.z};
        j["axis"] = {s.axis.x, s.axis.y, s.axis.z};
        j["shininess"] = s.shininess;
        if (o.level != Level::Needle) {
            j["phi_rad"] = s.phi;
            j["phi_deg"] = s.phi * 180 / kPi;
        }
        if (o.level == Level::Cone) j["part"] = s.part == 0 ? "front" : s.part == 1 ? "back" : "full";
        if (o.level == Level::Twig) j["model"] = o.linear ? "seed-linear-eq19-21" : "needle-normalised-medium";
        for (size_t c = 0; c < r.names.size(); ++c) j[r.names[c]] = r.rows[0][c];
        j["backend"] = r.gl.backend;
        j["renderer"] = r.gl.renderer;
        std::cout << j.dump(2) << "\n";
        return 0;
    }

    // Many samples, one per CSV row; columns absent from the file take the options' values.
    if (o.out.empty()) throw InputError("--csv", "--csv IN needs --out OUT (the CSV to write)");
    const Table t = readCsv(o.csv);
    const std::set<std::string> allowed = columnNames(lf);
    std::map<std::string, size_t> column;
    for (size_t c = 0; c < t.header.size(); ++c) {
        if (!allowed.count(t.header[c])) {
            std::string list;
            for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
            throw InputError(o.csv + ":1:" + std::to_string(c + 1), "unknown column '" + t.header[c] + "' for probe " +
                                                                       levelName(o.level) + " (expected: " + list + ")");
        }
        column[t.header[c]] = c;
    }
    size_t sizesGiven = 0;
    for (const auto& s : lf.optionalSizes) sizesGiven += (column.count(s) || defaults.count(s)) ? 1 : 0;
    if (sizesGiven != 0 && sizesGiven != lf.optionalSizes.size()) {
        std::string list;
        for (const auto& s : lf.optionalSizes) list += " " + s;
        throw InputError(o.csv, "give all of" + list + " (as columns or options) or none");
    }
    const bool withSizes = sizesGiven != 0;
    std::vector<ProbeSample> samples;
    samples.reserve(t.rows.size());
    for (size_t r = 0; r < t.rows.size(); ++r) {
        std::map<std::string, std::string> f = defaults;
        for (const auto& [name, c] : column) f[name] = t.rows[r][c];
        const std::string line = o.csv + ":" + std::to_string(t.lineOfRow[r]);
        auto where = [&](const std::string& name) {
            const auto it = column.find(name);
            if (it != column.end()) return line + ":" + std::to_string(it->second + 1) + " (column " + name + ")";
            // A vector as a whole (e.g. a zero vector): name its three columns.
            if (column.count(name + "x")) return line + " (columns " + name + "x," + name + "y," + name + "z)";
            return line + " (from option --" + optionOf(name) + ")";
        };
        samples.push_back(makeSample(o.level, f, withSizes, where));
    }
    // Check the output path before the GPU work.
    std::ofstream out(o.out);
    if (!out) throw InputError(o.out, "cannot write the output CSV");
    const Results res = samples.empty() ? Results{} : evaluate(o, samples, withSizes);
    std::vector<std::string> names = res.names;
    if (samples.empty()) { // still a well-formed file: header only
        names = o.level == Level::Twig ? std::vector<std::string>{"opacity", "diffuse", "specular"}
                                       : std::vector<std::string>{"diffuse", "specular"};
    }
    for (size_t c = 0; c < t.header.size(); ++c) out << t.header[c] << ",";
    for (size_t c = 0; c < names.size(); ++c) out << names[c] << (c + 1 < names.size() ? "," : "\n");
    for (size_t r = 0; r < t.rows.size(); ++r) {
        for (const std::string& cell : t.rows[r]) out << cell << ",";
        for (size_t c = 0; c < res.names.size(); ++c)
            out << formatNumber(res.rows[r][c]) << (c + 1 < res.names.size() ? "," : "\n");
    }
    if (!out) throw InputError(o.out, "writing the output CSV failed");
    std::cerr << "conifer: probe " << levelName(o.level) << ": " << samples.size() << " rows -> " << o.out << " ("
              << res.gl.backend << ", " << res.gl.renderer << ")\n";
    return 0;
}

void addCommonOptions(CLI::App* cmd, ProbeOptions& o, const LevelFields& lf) {
    auto add = [&](const std::string& name, const std::string& help) {
        cmd->add_option_function<std::string>("--" + name, [&o, name](const std::string& v) { o.given[name] = v; }, help);
    };
    add("L", "Direction to the light x,y,z (normalised; any length but zero)");
    add("V", "Direction to the eye x,y,z (normalised)");
    add("axis", "Needle axis (needle) or cone / twig axis x,y,z (normalised)");
    add("shininess", "Phong exponent n, in [1, 10000]");
    for (const std::string& name : lf.required) {
        if (name == "phi") add("phi", "Needle-to-axis angle: radians, or degrees with a suffix (45deg)");
        if (name == "part") add("part", "front | back | full (default full)");
        if (name == "needles") add("needles", "Needles per cone N");
        if (name == "radius") add("radius", "Needle radius r (world units)");
        if (name == "length") add("length", "Needle length l (world units)");
        if (name == "spacing") add("spacing", "Cone spacing dh along the twig (world units)");
    }
    for (const std::string& name : lf.optionalSizes) {
        if (name == "needles") add("needles", "Needles per cone N (with --radius --length --pixel-area: pixel fractions)");
        if (name == "radius") add("radius", "Needle radius r (world units)");
        if (name == "length") add("length", "Needle length l (world units)");
        if (name == "pixel-area") add("pixel-area", "Pixel footprint S_pix (world units squared) at the object");
    }
    cmd->add_option("--csv", o.csv, "Evaluate many inputs: CSV with a header row naming the columns (see docs/probe.md)");
    cmd->add_option("--out", o.out, "Output CSV for --csv: the input columns and the results");
    cmd->add_option("--backend", o.backend, "GL backend: auto | egl | osmesa")->capture_default_str();
}

} // namespace

void addProbeCommand(CLI::App& app, Action& action) {
    CLI::App* probe = app.add_subcommand("probe", "Evaluate the analytic needle / cone / twig shaders (the real GLSL) and print the values");
    probe->require_subcommand(1);
    const std::pair<const char*, Level> levels[] = {{"needle", Level::Needle}, {"cone", Level::Cone}, {"twig", Level::Twig}};
    const char* help[] = {"Level 1: one needle's R_d (Eq 1), R_s (Eq 3) and, with sizes, opacity (Eq 5 with caps)",
                          "Level 2: a needle cone's diffuse, specular, opacity per unit l*A (Eq 6, 8, 10)",
                          "Level 3: a twig's opacity, diffuse, specular over its width and period, self-shadowed"};
    int k = 0;
    for (const auto& [name, level] : levels) {
        auto o = std::make_shared<ProbeOptions>();
        o->level = level;
        CLI::App* cmd = probe->add_subcommand(name, help[k++]);
        addCommonOptions(cmd, *o, fieldsOf(level));
        if (level == Level::Twig) cmd->add_flag("--linear", o->linear, "The seed's linear Eq 19-21 instead of the shader's model");
        cmd->callback([&action, o] { action = [o] { return runProbe(*o); }; });
    }
}

} // namespace conifer::app
