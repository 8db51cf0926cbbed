// `conifer probe needle|cone|twig` run as the real binary (it evaluates the GLSL on a headless
// context): hand cases with exact values, random cases against the double-precision
// quadratures of tests/shading/reference.hpp, the CSV round trip, and bad input -> exit code 2
// with the option or CSV cell named.
#include "shading/reference.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

namespace {

using conifer::shading_ref::kPi;
using conifer::shading_ref::Vec;

struct ProcessResult {
    int code;
    std::string out, err;
};

std::string slurp(const std::string& path) {
    std::ifstream in(path);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

// Per test (ctest runs tests in parallel, each its own process).
std::string tempPath(const std::string& name) {
    return testing::TempDir() + "conifer_probe_" + testing::UnitTest::GetInstance()->current_test_info()->name() + "_" + name;
}

ProcessResult runConifer(const std::string& args) {
    const std::string out = tempPath("stdout"), err = tempPath("stderr");
    const std::string cmd = std::string(CONIFER_EXE) + " " + args + " >" + out + " 2>" + err;
    const int status = std::system(cmd.c_str());
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(out), slurp(err)};
}

nlohmann::json probeJson(const std::string& args) {
    const ProcessResult r = runConifer("probe " + args);
    EXPECT_EQ(r.code, 0) << args << "\n" << r.err;
    return nlohmann::json::parse(r.out);
}

// W(n) = B(1/2, (n+2)/2) = int cos^(n+1) over [-pi/2, pi/2].
double lobeWidth(double n) { return std::sqrt(kPi) * std::exp(std::lgamma(0.5 * n + 1) - std::lgamma(0.5 * n + 1.5)); }

std::string vecArg(const Vec& v) {
    char buf[128];
    std::snprintf(buf, sizeof buf, "%.9g,%.9g,%.9g", v.x, v.y, v.z);
    return buf;
}

} // namespace

// L = V normal to the axis: every lit point is seen, N.L = N.V = cos(alpha) over alpha in
// [-pi/2, pi/2], so R_d = int cos^2 / int cos = (pi/2) / 2 = pi/4 (Eq 1), and H = V gives
// R_s = int cos^(n+1) / 2 = W(n)/2 (Eq 3): pi/4 at n = 1. Opacity: the needle's side view is a
// 2r x l rectangle, 2 r l / S_pix; along the axis only the cap, pi r^2 / S_pix.
TEST(ProbeCli, NeedleHandCases) {
    nlohmann::json j = probeJson("needle --L 2,0,0 --V 1,0,0 --axis 0,0,3 --shininess 1 --radius 0.001 --length 0.05 --pixel-area 1e-3");
    EXPECT_NEAR(j["diffuse"].get<double>(), kPi / 4, 1e-6);
    EXPECT_NEAR(j["specular"].get<double>(), kPi / 4, 1e-5);
    EXPECT_NEAR(j["opacity"].get<double>(), 0.1, 1e-6);
    EXPECT_NEAR(j["axis"][2].get<double>(), 1.0, 1e-7); // normalised
    j = probeJson("needle --L 1,0,0 --V 1,0,0 --axis 0,0,1 --shininess 10");
    EXPECT_NEAR(j["specular"].get<double>(), lobeWidth(10) / 2, 1e-5);
    EXPECT_FALSE(j.contains("opacity"));
    // L normal to V, both normal to the axis: Delta = pi/2, R_d = s_l (sin D + (pi - D) cos D)/4 = 1/4.
    j = probeJson("needle --L 0,1,0 --V 1,0,0 --axis 0,0,1 --shininess 10");
    EXPECT_NEAR(j["diffuse"].get<double>(), 0.25, 1e-6);
    // Light along the axis: no lateral point is lit.
    j = probeJson("needle --L 0,0,1 --V 1,0,0 --axis 0,0,1 --shininess 10");
    EXPECT_NEAR(j["diffuse"].get<double>(), 0.0, 1e-6);
    j = probeJson("needle --L 1,0,0 --V 0,0,1 --axis 0,0,1 --shininess 1 --radius 0.001 --length 0.05 --pixel-area 1e-3");
    EXPECT_NEAR(j["opacity"].get<double>(), kPi * 1e-6 / 1e-3, 1e-7);
}

TEST(ProbeCli, NeedleRandomCasesMatchQuadrature) {
    const Vec cases[][3] = {{{0.3, -0.8, 0.5}, {0.9, 0.2, -0.1}, {0.1, 0.4, 1.0}},
                            {{-0.5, 0.5, 0.7}, {0.2, 0.9, 0.4}, {1.0, 0.0, 0.2}},
                            {{0.0, 0.1, 1.0}, {0.7, -0.7, 0.1}, {0.3, 0.3, 0.9}}};
    for (const auto& c : cases) {
        const Vec L = glm::normalize(c[0]), V = glm::normalize(c[1]), a = glm::normalize(c[2]);
        const double n = 30;
        const nlohmann::json j = probeJson("needle --L " + vecArg(c[0]) + " --V " + vecArg(c[1]) + " --axis " +
                                           vecArg(c[2]) + " --shininess 30");
        const double sV = conifer::shading_ref::sv(V, a);
        EXPECT_NEAR(j["diffuse"].get<double>(), conifer::shading_ref::needleDiffuseWeighted(L, V, a) / sV, 2e-5);
        EXPECT_NEAR(j["specular"].get<double>(), conifer::shading_ref::needleSpecularWeighted(L, V, a, n) / sV,
                    2e-5 * lobeWidth(n));
    }
}

// V = L along the cone axis: every needle has s_v = s_l = sin phi and Delta = 0, so per unit
// l A the full cone gives opacity int s_v = 2 pi sin phi and diffuse 2 pi sin^2 phi pi/4.
TEST(ProbeCli, ConeHandCasesAndAngleUnits) {
    const double phi = 40 * kPi / 180;
    nlohmann::json j = probeJson("cone --L 0,0,1 --V 0,0,5 --axis 0,0,1 --phi 40deg --shininess 10");
    EXPECT_NEAR(j["opacity"].get<double>(), 2 * kPi * std::sin(phi), 1e-4);
    EXPECT_NEAR(j["diffuse"].get<double>(), kPi * kPi / 2 * std::sin(phi) * std::sin(phi), 1e-4);
    EXPECT_NEAR(j["phi_rad"].get<double>(), phi, 1e-12);
    const nlohmann::json rad = probeJson("cone --L 0,0,1 --V 0,0,5 --axis 0,0,1 --phi 0.6981317008 --shininess 10");
    EXPECT_NEAR(rad["opacity"].get<double>(), j["opacity"].get<double>(), 1e-6);
    // Side view, oblique light: each half against the adaptive reference.
    const Vec L = glm::normalize(Vec(0.4, 0.3, 0.8)), V = glm::normalize(Vec(1, 0.2, 0.1)), a(0, 0, 1);
    for (const char* part : {"front", "back"}) {
        j = probeJson(std::string("cone --L ") + vecArg(L) + " --V " + vecArg(V) + " --axis 0,0,1 --phi 30deg --shininess 20 --part " + part);
        const auto ref = conifer::shading_ref::coneHalf(L, V, a, 30 * kPi / 180, 20, std::string(part) == "front");
        EXPECT_NEAR(j["opacity"].get<double>(), ref.opacity, 1e-3 * kPi) << part;
        EXPECT_NEAR(j["diffuse"].get<double>(), ref.diffuse, 1e-3 * kPi * kPi / 4) << part;
        EXPECT_NEAR(j["specular"].get<double>(), ref.specular, 1e-2 * std::max(ref.specular, 1e-3)) << part;
    }
}

// A sparse twig (A = 2Nr/(pi R) = 0.01, R/dh = 0.1): self-shadowing and overlap are
// negligible, so the twig's band opacity is the level-2 first order, the cone's needle area
// N r l/pi int s_v d theta per band area 2 R dh s_V (docs/twig.md: within 0.45 %).
TEST(ProbeCli, SparseTwigIsFirstOrderLevel2) {
    const double N = 20, l = 0.05, phi = kPi / 4, R = l * std::sin(phi);
    const double r = 0.01 * kPi * R / (2 * N), dh = R / 0.1;
    const Vec V = glm::normalize(Vec(1, 0, 0.3)), L = glm::normalize(Vec(0.3, 0.8, 0.2)), a(0, 0, 1);
    char args[512];
    std::snprintf(args, sizeof args, "twig --L %s --V %s --axis 0,0,1 --phi 45deg --needles 20 --radius %.9g --length 0.05 --spacing %.9g --shininess 20",
                  vecArg(L).c_str(), vecArg(V).c_str(), r, dh);
    const nlohmann::json j = probeJson(args);
    const auto f = conifer::shading_ref::coneHalf(L, V, a, phi, 20, true);
    const auto b = conifer::shading_ref::coneHalf(L, V, a, phi, 20, false);
    const double band = 2 * R * dh * conifer::shading_ref::sv(V, a);
    const double firstOrder = N * r * l / kPi * (f.opacity + b.opacity) / band;
    EXPECT_NEAR(j["opacity"].get<double>(), firstOrder, 0.02 * firstOrder);
    const nlohmann::json lin = probeJson(std::string(args) + " --linear");
    EXPECT_EQ(lin["model"], "seed-linear-eq19-21");
    EXPECT_GT(lin["opacity"].get<double>(), 0.0);
}

// CSV: a header naming the columns, one sample per row; missing columns from the options;
// the output repeats the input cells verbatim and adds the results, equal to single runs.
TEST(ProbeCli, CsvRoundTrip) {
    const std::string in = tempPath("in.csv"), out = tempPath("out.csv");
    {
        std::ofstream f(in);
        f << "Lx,Ly,Lz,Vx,Vy,Vz,axisx,axisy,axisz,radius\n"
          << "2,0,0,1,0,0,0,0,3,0.001\n"
          << "0,1,0, 1,0,0,0,0,1,0.002\n"
          << "\n"
          << "0.3,-0.8,0.5,0.9,0.2,-0.1,0.1,0.4,1,0.0005\n";
    }
    const ProcessResult r = runConifer("probe needle --csv " + in + " --out " + out + " --shininess 10 --length 0.05 --pixel-area 1e-3");
    ASSERT_EQ(r.code, 0) << r.err;
    std::ifstream f(out);
    std::string line;
    std::getline(f, line);
    EXPECT_EQ(line, "Lx,Ly,Lz,Vx,Vy,Vz,axisx,axisy,axisz,radius,diffuse,specular,projected_area,opacity");
    std::vector<std::vector<std::string>> rows;
    while (std::getline(f, line)) {
        std::vector<std::string> cells;
        std::stringstream s(line);
        std::string c;
        while (std::getline(s, c, ',')) cells.push_back(c);
        rows.push_back(cells);
    }
    ASSERT_EQ(rows.size(), 3u);
    EXPECT_EQ(rows[1][3], "1"); // verbatim (trimmed) input cell
    const char* single[] = {"--L 2,0,0 --V 1,0,0 --axis 0,0,3 --radius 0.001",
                            "--L 0,1,0 --V 1,0,0 --axis 0,0,1 --radius 0.002",
                            "--L 0.3,-0.8,0.5 --V 0.9,0.2,-0.1 --axis 0.1,0.4,1 --radius 0.0005"};
    for (size_t i = 0; i < rows.size(); ++i) {
        ASSERT_EQ(rows[i].size(), 14u);
        const nlohmann::json j = probeJson(std::string("needle ") + single[i] + " --shininess 10 --length 0.05 --pixel-area 1e-3");
        const char* names[] = {"diffuse", "specular", "projected_area", "opacity"};
        for (int c = 0; c < 4; ++c) {
            const double v = std::stod(rows[i][static_cast<size_t>(10 + c)]), ref = j[names[c]].get<double>();
            EXPECT_NEAR(v, ref, 1e-7 * std::max(1.0, std::abs(ref))) << i << " " << names[c];
        }
    }
    EXPECT_NEAR(std::stod(rows[0][10]), kPi / 4, 1e-6);
    EXPECT_NEAR(std::stod(rows[1][10]), 0.25, 1e-6);
}

// Bad input: exit code 2 and the message names the option, or the CSV file:line:column.
TEST(ProbeCli, BadInputExitsTwoAndSaysWhere) {
    const std::string good = " --L 1,0,0 --V 1,0,0 --axis 0,0,1 --shininess 10";
    struct Case {
        std::string args, where;
    };
    const std::string bad = tempPath("bad.csv"), zero = tempPath("zero.csv"), unknown = tempPath("unknown.csv");
    std::ofstream(bad) << "Lx,Ly,Lz\n1,0,0\n1,abc,0\n";
    std::ofstream(zero) << "Vx,Vy,Vz\n1,0,0\n0,0,0\n";
    std::ofstream(unknown) << "Lx,colour\n1,2\n";
    const Case cases[] = {
        {"needle --L 0,0,0 --V 1,0,0 --axis 0,0,1 --shininess 10", "--L"},
        {"needle --L nan,0,1 --V 1,0,0 --axis 0,0,1 --shininess 10", "--L"},
        {"needle --L 1,0,0 --V 1,0,0 --axis 0,0,1 --shininess 1e40", "--shininess"},
        {"needle --L 1,0,0 --V 1,0,0 --axis 0,0,1 --shininess 0", "--shininess"},
        {"needle --L 1,0,0 --V 1,0,0 --axis 0,0 --shininess 10", "--axis"},
        {"needle" + good + " --radius 0.001", "--radius"},
        {"needle" + good + " --radius -1 --length 1 --pixel-area 1", "--radius"},
        {"needle --V 1,0,0 --axis 0,0,1 --shininess 10", "--L"},
        {"cone" + good + " --phi 100deg", "--phi"},
        {"cone" + good + " --phi 45", "--phi"}, // radians by default: 45 rad is no cone angle
        {"cone" + good + " --phi 45deg --part sideways", "--part"},
        {"twig" + good + " --phi 45deg --needles 2.5 --radius 1e-4 --length 0.05 --spacing 0.01", "--needles"},
        {"twig" + good + " --phi 45deg --needles 20 --radius 1 --length 0.05 --spacing 0.01", "--radius"},
        {"twig" + good + " --phi 45deg --needles 20 --radius 1e-4 --length 0.05 --spacing 0", "--spacing"},
        {"needle --csv " + bad + " --out " + tempPath("o.csv") + " --V 1,0,0 --axis 0,0,1 --shininess 1", bad + ":3:2 (column Ly)"},
        {"needle --csv " + zero + " --out " + tempPath("o.csv") + " --L 1,0,0 --axis 0,0,1 --shininess 1", zero + ":3 (columns Vx,Vy,Vz)"},
        {"needle --csv " + unknown + " --out " + tempPath("o.csv"), "unknown column 'colour'"},
        {"needle --csv " + tempPath("missing.csv") + " --out " + tempPath("o.csv"), "cannot open"},
        {"needle --csv " + bad, "--csv"},
        {"needle" + good + " --out x.csv", "--out"},
        {"needle" + good + " --backend vulkan", "vulkan"},
    };
    for (const Case& c : cases) {
        const ProcessResult r = runConifer("probe " + c.args);
        EXPECT_EQ(r.code, 2) << c.args << "\n" << r.err;
        EXPECT_NE(r.err.find(c.where), std::string::npos) << c.args << "\nstderr: " << r.err;
        EXPECT_EQ(r.out, "") << c.args;
    }
}
