// tests/lod/test_lod_isolated on the species' needles (docs/species.md): one needle, one
// needle cone and one twig of the Scots pine (l 5.5 cm, r 0.9 mm, phi 40 deg, N 16, dh 1.1 cm)
// and of the Norway spruce (l 2 cm, r 0.6 mm, phi 60 deg, N 16, dh 1 cm), levels 1-3 against
// level 0, each seen where auto uses it: the seed pine's pixel footprints (0.107, 0.29,
// 0.9 m) times the cone radius R = l sin(phi) over the seed pine's (0.35 sin 45 deg), so the
// elements cover the same pixels as in test_lod_isolated. Coverage and radiance apart, over
// black and white (lodtest::measureIsolated). Figures printed ("[lod-iso-species] ...") and
// copied into docs/species.md.
#include "forest/needle_cone.hpp"
#include "forest/twig.hpp"
#include "render/frame_renderer.hpp"
#include "scene/scene.hpp"
#include "world/world.hpp"

#include "lod_isolated.hpp"
#include "support/gl_suite.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <ostream>
#include <string>
#include <glm/geometric.hpp>
#include <glm/trigonometric.hpp>

using namespace conifer;
using lodtest::Measure;

namespace {

struct SpeciesNeedles {
    const char* name;
    double lengthWorld, radiusWorld, angleDeg, spacingWorld;
    int perCone;
    // Regression guards (measured worst + margin, docs/species.md): coverage and mean
    // radiance of level 1 on a needle; of levels 1, 2 on a cone (outside the exact side
    // view for level 2); of levels 1, 2, 3 on a twig.
    double needleCov, needleRad, coneCov1, coneCov2, coneRad2, twigCov[4], twigRad[4];
};
// Measured (llvmpipe, docs/species.md): Scots pine needle 4.6 / 5.3 %, cone level 1 +62.6 %
// (the exact side view, where needle theta and pi - theta project onto one line, as for the
// seed's pine), level 2 outside it 0.5 / 6.3 %, twig levels 1-3 coverage 9.5 / 11.2 / 7.5 %,
// radiance 9.0 / 14.0 / 10.1 %; Norway spruce needle 2.7 / 2.7 %, cone level 1 +77.2 %,
// level 2 outside the side view 1.8 / 5.1 %, twig 26.4 / 9.0 / 6.9 %, 16.0 / 8.1 / 16.0 %.
// Guards: those plus about a third. Level 3's light since the tabulated twig (issue #16,
// docs/twig.md): Scots pine twig radiance per view side / oblique / near-axis / away /
// vertical +2.0 / −4.7 / +14.9 / +10.0 / +3.5 % (the medium's +8.4 / −8.5 / +10.1 / +6.4 /
// +7.4 %): better in three views, worse near the axis of this 8-cone twig (the table is
// ray cast on a long twig), so its guard 0.13 → 0.19; Norway spruce +1.7 / −1.0 / +5.1 / +6.9 /
// +5.0 % (worst 16.0 → 6.9 %; its guard kept). Level 1's twig coverage since the strip
// overlap table (render::stripOverlapTable): Scots pine 9.5 → 2.5 % (guard 0.13 → 0.05),
// Norway spruce 26.4 → 19.6 % (side; vertical +15.7 %: exact side views of its cones, where
// needles theta and pi - theta coincide, which a table averaged over views cannot see;
// guard 0.33 → 0.26); radiance 10.6 / 16.7 %.
const SpeciesNeedles kSpecies[] = {
    {"scots_pine", 0.055, 0.0009, 40, 0.011, 16, 0.09, 0.09, 0.80, 0.05, 0.09, {0, 0.05, 0.15, 0.10},
     {0, 0.12, 0.18, 0.19}},
    {"norway_spruce", 0.025, 0.0006, 60, 0.01, 16, 0.09, 0.09, 0.95, 0.05, 0.08, {0, 0.26, 0.12, 0.09},
     {0, 0.20, 0.11, 0.20}},
};

void PrintTo(const SpeciesNeedles& s, std::ostream* os) { *os << s.name; }

forest::NeedleParams needlesOf(const SpeciesNeedles& s, int perCone) {
    forest::NeedleParams p;
    p.needlesPerCone = perCone;
    p.needleLengthWorld = s.lengthWorld;
    p.needleRadiusWorld = s.radiusWorld;
    p.needleAngleRad = glm::radians(s.angleDeg);
    p.coneSpacingWorld = s.spacingWorld;
    return p;
}


using lodtest::kDirToEye;
using lodtest::kViews;
using lodtest::View;

class LodIsolatedSpeciesGl : public conifer::testing::GlSuite,
                             public ::testing::WithParamInterface<SpeciesNeedles> {
protected:
    double scale() const {
        const SpeciesNeedles& s = GetParam();
        return s.lengthWorld * std::sin(glm::radians(s.angleDeg)) / (0.35 * std::sin(glm::radians(45.0)));
    }
    Measure measure(const forest::TreeModel& model, int level, double pixelWorld, int size, int spp) {
        const int refScale = level == 0 ? 128 : 1;
        return lodtest::measureIsolated(*shaders_, model, level, kDirToEye, 60, pixelWorld * scale(), size,
                                        level == 0 ? 1 : spp, refScale);
    }
    void report(const char* what, const char* view, const Measure& ref, const Measure& m, double& worstCov,
                double& worstRad) {
        const double cov = m.coverage / ref.coverage - 1, rad = m.meanRadiance() / ref.meanRadiance() - 1;
        std::printf("[lod-iso-species] %-13s %-22s %-9s coverage %+6.1f %%, mean radiance %+6.1f %% (ref %.3f px)\n",
                    GetParam().name, what, view, 100 * cov, 100 * rad, ref.coverage);
        worstCov = std::max(worstCov, std::abs(cov));
        worstRad = std::max(worstRad, std::abs(rad));
    }
};

} // namespace

TEST_P(LodIsolatedSpeciesGl, OneNeedleLevel1MatchesExplicit) {
    const SpeciesNeedles& s = GetParam();
    double wc = 0, wr = 0;
    for (const View& v : kViews) {
        const forest::TreeModel m = lodtest::isolatedTwig(needlesOf(s, 1), 1, v.axis);
        report("needle, level 1 vs 0", v.name, measure(m, 0, 0.107, 12, 256), measure(m, 1, 0.107, 12, 64), wc, wr);
    }
    std::printf("[lod-iso-species] %s needle level 1: worst coverage %.1f %%, radiance %.1f %%\n", s.name, 100 * wc,
                100 * wr);
    EXPECT_LT(wc, s.needleCov);
    EXPECT_LT(wr, s.needleRad);
}

TEST_P(LodIsolatedSpeciesGl, OneConeLevels1And2MatchExplicit) {
    const SpeciesNeedles& s = GetParam();
    double wc1 = 0, wr1 = 0, wc2 = 0, wr2 = 0, wc2o = 0, wr2o = 0;
    for (const View& v : kViews) {
        const forest::TreeModel m = lodtest::isolatedTwig(needlesOf(s, s.perCone), 1, v.axis);
        report("cone, level 1 vs 0", v.name, measure(m, 0, 0.107, 12, 256), measure(m, 1, 0.107, 12, 64), wc1, wr1);
        const Measure ref2 = measure(m, 0, 0.29, 6, 256), l2 = measure(m, 2, 0.29, 6, 16);
        report("cone, level 2 vs 0", v.name, ref2, l2, wc2, wr2);
        if (std::string(v.name) != "side") {
            wc2o = std::max(wc2o, std::abs(l2.coverage / ref2.coverage - 1));
            wr2o = std::max(wr2o, std::abs(l2.meanRadiance() / ref2.meanRadiance() - 1));
        }
    }
    std::printf("[lod-iso-species] %s cone level 1: worst coverage %.1f %%, radiance %.1f %%; level 2: %.1f %%, "
                "%.1f %% (outside the side view %.1f %%, %.1f %%)\n",
                s.name, 100 * wc1, 100 * wr1, 100 * wc2, 100 * wr2, 100 * wc2o, 100 * wr2o);
    EXPECT_LT(wc1, s.coneCov1);
    EXPECT_LT(wc2o, s.coneCov2);
    EXPECT_LT(wr2o, s.coneRad2);
}

TEST_P(LodIsolatedSpeciesGl, OneTwigLevels1To3MatchExplicit) {
    const SpeciesNeedles& s = GetParam();
    double wc[4] = {0, 0, 0, 0}, wr[4] = {0, 0, 0, 0};
    const double pixel[4] = {0, 0.107, 0.29, 0.9};
    for (const View& v : kViews) {
        const forest::TreeModel m = lodtest::isolatedTwig(needlesOf(s, s.perCone), 8, v.axis);
        for (int level = 1; level <= 3; ++level) {
            const int size = level == 3 ? 6 : 24 / level;
            char what[64];
            std::snprintf(what, sizeof what, "twig, level %d vs 0", level);
            report(what, v.name, measure(m, 0, pixel[level], size, 256), measure(m, level, pixel[level], size, 16),
                   wc[level], wr[level]);
        }
    }
    for (int level = 1; level <= 3; ++level) {
        std::printf("[lod-iso-species] %s twig level %d: worst coverage %.1f %%, radiance %.1f %%\n", s.name, level,
                    100 * wc[level], 100 * wr[level]);
        EXPECT_LT(wc[level], s.twigCov[level]) << "level " << level;
        EXPECT_LT(wr[level], s.twigRad[level]) << "level " << level;
    }
}

INSTANTIATE_TEST_SUITE_P(Species, LodIsolatedSpeciesGl, ::testing::ValuesIn(kSpecies),
                         [](const ::testing::TestParamInfo<SpeciesNeedles>& info) { return std::string(info.param.name); });
