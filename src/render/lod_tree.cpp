#include "render/lod_tree.hpp"

#include "render/lod_pass.hpp"
#include "render/tree_volume_cache.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <glm/common.hpp>
#include <glm/geometric.hpp>

namespace conifer::render {

std::vector<TreeElementGpu> treeElements(const forest::TreeModel& tree) {
    std::vector<TreeElementGpu> out;
    for (const forest::TwigPlacement& t : tree.twigs) {
        if (t.coneCount <= 0) continue;
        const double dh = forest::twigConeSpacingWorld(tree.cone, t);
        out.push_back({glm::vec4(glm::vec3(t.base), static_cast<float>(t.coneCount * dh)),
                       glm::vec4(glm::vec3(t.axis), 0.0f), glm::vec4(static_cast<float>(t.coneCount), static_cast<float>(dh), 0, 0)});
    }
    for (const forest::BranchSegment& s : tree.segments) {
        if (!(s.lengthWorld > 0)) continue;
        out.push_back({glm::vec4(glm::vec3(s.base), static_cast<float>(s.lengthWorld)), glm::vec4(glm::vec3(s.axis), 1.0f),
                       glm::vec4(static_cast<float>(0.5 * (s.radiusBaseWorld + s.radiusTopWorld)), 0, 0, 0)});
    }
    return out;
}

std::vector<glm::vec2> treeDensityHalved(const std::vector<glm::vec2>& density, glm::ivec3 size, double cellWorld) {
    const glm::ivec3 half = size / 2;
    std::vector<glm::vec2> out(static_cast<std::size_t>(half.x) * half.y * half.z, glm::vec2(0.0f));
    auto at = [&](int x, int y, int z) { return density[(static_cast<std::size_t>(z) * size.y + y) * size.x + x]; };
    for (int z = 0; z < half.z; ++z)
        for (int y = 0; y < half.y; ++y)
            for (int x = 0; x < half.x; ++x) {
                glm::dvec2 cell[8], sum(0.0);
                for (int k = 0; k < 8; ++k) {
                    cell[k] = glm::dvec2(at(2 * x + (k & 1), 2 * y + (k >> 1 & 1), 2 * z + (k >> 2)));
                    sum += cell[k];
                }
                const double total = sum.x + sum.y;
                if (!(total > 0)) continue;
                // Along each axis a, its 4 columns of 2 cells: the mean of their transmittances
                // exp(−(ρ_1 + ρ_2) cell) is that of the coarse cell, exp(−ρ̄_a 2 cell).
                double rho = 0;
                for (int a = 0; a < 3; ++a) {
                    const int step = 1 << a; // the index bit of axis a
                    double transmittance = 0;
                    for (int k = 0; k < 8; ++k) {
                        if (k & step) continue;
                        const glm::dvec2 column = cell[k] + cell[k | step];
                        transmittance += 0.25 * std::exp(-(column.x + column.y) * cellWorld);
                    }
                    rho += -std::log(transmittance) / (2.0 * cellWorld) / 3.0;
                }
                out[(static_cast<std::size_t>(z) * half.y + y) * half.x + x] = glm::vec2(sum * (rho / total));
            }
    return out;
}

glm::dvec2 TreeVolumeGrid::integral() const {
    glm::dvec2 sum(0.0);
    for (const glm::vec2& d : density) sum += glm::dvec2(d);
    return sum * (double(cellWorld) * cellWorld * cellWorld);
}

TreeVolumeGrid treeVolumeGrid(const forest::TreeModel& tree, const std::vector<TreeElementGpu>& elements,
                              const std::vector<float>& meanCoverage) {
    TreeVolumeGrid g;
    const glm::dvec3 lo = tree.bounds.min, hi = tree.bounds.max;
    const double cell = treeVolumeCellWorld(tree) * kTreeVolumeCells / kTreeVolumeGridCells;
    g.cellWorld = static_cast<float>(cell);
    // Cells over the bounds, plus one empty cell each side: the density falls to zero at the
    // grid's faces, where the trilinear lookup would otherwise clamp.
    const glm::dvec3 extent = hi - lo;
    for (int a = 0; a < 3; ++a) g.size[a] = std::max(1, static_cast<int>(std::ceil(extent[a] / cell - 1e-9))) + 2;
    const glm::dvec3 centre = 0.5 * (lo + hi);
    g.min = glm::vec3(centre - 0.5 * cell * glm::dvec3(g.size));
    g.max = glm::vec3(centre + 0.5 * cell * glm::dvec3(g.size));
    g.density.assign(static_cast<std::size_t>(g.size.x) * g.size.y * g.size.z, glm::vec2(0.0f));
    const double volume = cell * cell * cell;
    auto at = [&](int x, int y, int z) -> glm::vec2& {
        return g.density[(static_cast<std::size_t>(z) * g.size.y + y) * g.size.x + x];
    };
    for (std::size_t i = 0; i < elements.size(); ++i) {
        const TreeElementGpu& e = elements[i];
        const double c = i < meanCoverage.size() ? meanCoverage[i] : 0.0;
        if (!(c > 0)) continue;
        const int channel = e.axisKind.w > 0.5f ? 1 : 0;
        const double len = e.baseLength.w;
        const int samples = std::max(1, static_cast<int>(std::ceil(len / (0.5 * cell))));
        for (int k = 0; k < samples; ++k) {
            const glm::dvec3 p = glm::dvec3(e.baseLength) + glm::dvec3(e.axisKind) * ((k + 0.5) / samples * len);
            // Continuous texel coordinates (texel centres at cell centres), trilinear weights.
            const glm::dvec3 u = (p - glm::dvec3(g.min)) / cell - 0.5;
            const glm::ivec3 i0 = glm::ivec3(glm::floor(u));
            const glm::dvec3 f = u - glm::dvec3(i0);
            for (int corner = 0; corner < 8; ++corner) {
                const glm::ivec3 o(corner & 1, (corner >> 1) & 1, corner >> 2);
                const glm::ivec3 j = glm::clamp(i0 + o, glm::ivec3(0), g.size - 1);
                const double w = (o.x ? f.x : 1 - f.x) * (o.y ? f.y : 1 - f.y) * (o.z ? f.z : 1 - f.z);
                at(j.x, j.y, j.z)[channel] += static_cast<float>(w * c / samples / volume);
            }
        }
    }
    return g;
}

TreeOccupancy treeOccupancy(const TreeVolumeGrid& grid, int blockCells) {
    TreeOccupancy o;
    o.blockCells = std::max(1, blockCells);
    for (int a = 0; a < 3; ++a) o.size[a] = (grid.size[a] + o.blockCells - 1) / o.blockCells;
    o.occupied.assign(static_cast<std::size_t>(o.size.x) * o.size.y * o.size.z, 0);
    // Each non-zero cell marks every block whose lookups read it: those its own index, one
    // less and one more fall in (a point in block b reads cells b*B - 1 ... (b+1)*B).
    for (int z = 0; z < grid.size.z; ++z)
        for (int y = 0; y < grid.size.y; ++y)
            for (int x = 0; x < grid.size.x; ++x) {
                const glm::vec2 d = grid.density[(static_cast<std::size_t>(z) * grid.size.y + y) * grid.size.x + x];
                if (!(d.x > 0 || d.y > 0)) continue;
                const glm::ivec3 c(x, y, z);
                const glm::ivec3 lo = glm::max((c - 1) / o.blockCells, glm::ivec3(0));
                const glm::ivec3 hi = glm::min((c + 1) / o.blockCells, o.size - 1);
                for (int bz = lo.z; bz <= hi.z; ++bz)
                    for (int by = lo.y; by <= hi.y; ++by)
                        for (int bx = lo.x; bx <= hi.x; ++bx)
                            o.occupied[(static_cast<std::size_t>(bz) * o.size.y + by) * o.size.x + bx] = 1;
            }
    return o;
}

TreeCrownHull treeCrownHull(const TreeVolumeGrid& grid) {
    TreeCrownHull hull;
    const glm::vec3 cell = (grid.max - grid.min) / glm::max(glm::vec3(grid.size), glm::vec3(1.0f));
    // Where a lookup reads cell c (its centre ± one cell on each axis, within the grid box):
    // the height range and the largest distance from the axis of each non-zero cell's region.
    struct Region { float y0, y1, r; };
    std::vector<Region> regions;
    float yLow = 1e30f, yHigh = -1e30f;
    for (int z = 0; z < grid.size.z; ++z)
        for (int y = 0; y < grid.size.y; ++y)
            for (int x = 0; x < grid.size.x; ++x) {
                const glm::vec2 d = grid.density[(static_cast<std::size_t>(z) * grid.size.y + y) * grid.size.x + x];
                if (!(d.x > 0 || d.y > 0)) continue;
                const glm::vec3 centre = grid.min + (glm::vec3(x, y, z) + 0.5f) * cell;
                const glm::vec3 lo = glm::max(centre - cell, grid.min), hi = glm::min(centre + cell, grid.max);
                const float rx = std::max(std::abs(lo.x), std::abs(hi.x)), rz = std::max(std::abs(lo.z), std::abs(hi.z));
                regions.push_back({lo.y, hi.y, std::sqrt(rx * rx + rz * rz)});
                yLow = std::min(yLow, lo.y);
                yHigh = std::max(yHigh, hi.y);
            }
    if (regions.empty()) return hull;
    hull.empty = false;
    constexpr int slabs = kTreeCrownRings - 1;
    const float dy = std::max(yHigh - yLow, 1e-6f) / slabs;
    std::array<float, slabs> slab{};
    for (const Region& g : regions) {
        const int s0 = std::clamp(static_cast<int>(std::floor((g.y0 - yLow) / dy)), 0, slabs - 1);
        const int s1 = std::clamp(static_cast<int>(std::floor((g.y1 - yLow) / dy)), 0, slabs - 1);
        for (int s = s0; s <= s1; ++s) slab[static_cast<std::size_t>(s)] = std::max(slab[static_cast<std::size_t>(s)], g.r);
    }
    // The N-gon around a circle of radius r has its vertices at r / cos(π / N); a hair more
    // for the float rounding of the shader's projection.
    const float circumscribe = 1.0001f / std::cos(3.14159265358979323846f / kTreeCrownRingPoints);
    for (int i = 0; i < kTreeCrownRings; ++i) {
        const float below = i > 0 ? slab[static_cast<std::size_t>(i - 1)] : 0.0f;
        const float above = i < slabs ? slab[static_cast<std::size_t>(i)] : 0.0f;
        hull.rings[static_cast<std::size_t>(i)] = {yLow + dy * i, std::max(below, above) * circumscribe};
    }
    return hull;
}

namespace {

// A resolved twig's alpha across its strip (glsl/lod/twig_strip.frag: the medium's chord
// opacity, lodTwigChordOpacity, scaled to the twig's union): the chord's depth through a
// medium of density ∝ 1/ρ (lib/twig.glsl twigChordOpacity), τ(u) ∝ asinh(√(1 − u²) / |u|)
// at offset u of R, with its depth scale chosen so that the width mean is the strip's mean
// alpha a. kResolvedMeans means a = (i + ½) / kResolvedMeans, kResolvedOffsets offsets |u|.
constexpr int kResolvedMeans = 64, kResolvedOffsets = 32;
struct ResolvedTwigProfile {
    std::array<float, kResolvedMeans * kResolvedOffsets> alpha{};
    ResolvedTwigProfile() {
        std::array<double, kResolvedOffsets> depth{};
        for (int j = 0; j < kResolvedOffsets; ++j) {
            const double u = (j + 0.5) / kResolvedOffsets;
            depth[static_cast<std::size_t>(j)] = std::asinh(std::sqrt(1.0 - u * u) / std::max(u, 0.02));
        }
        auto mean = [&](double k) {
            double m = 0;
            for (double t : depth) m += (1.0 - std::exp(-k * t)) / kResolvedOffsets;
            return m;
        };
        for (int i = 0; i < kResolvedMeans; ++i) {
            const double target = (i + 0.5) / kResolvedMeans;
            double lo = 0, hi = 1;
            while (mean(hi) < target && hi < 1e6) hi *= 2;
            for (int it = 0; it < 50; ++it) ((mean(0.5 * (lo + hi)) < target) ? lo : hi) = 0.5 * (lo + hi);
            for (int j = 0; j < kResolvedOffsets; ++j)
                alpha[static_cast<std::size_t>(i * kResolvedOffsets + j)] =
                    static_cast<float>(1.0 - std::exp(-0.5 * (lo + hi) * depth[static_cast<std::size_t>(j)]));
        }
    }
    // Alpha at offset u (of R) across a strip of mean alpha a.
    float at(double a, double u) const {
        const int i = std::clamp(static_cast<int>(a * kResolvedMeans), 0, kResolvedMeans - 1);
        const int j = std::clamp(static_cast<int>(std::abs(u) * kResolvedOffsets), 0, kResolvedOffsets - 1);
        // Between the tabulated means, linearly (a is exact at the nodes' centres).
        const double x = a * kResolvedMeans - 0.5 - i;
        const int i2 = std::clamp(x < 0 ? i - 1 : i + 1, 0, kResolvedMeans - 1);
        const double f = std::min(std::abs(x), 1.0);
        return static_cast<float>((1 - f) * alpha[static_cast<std::size_t>(i * kResolvedOffsets + j)] +
                                  f * alpha[static_cast<std::size_t>(i2 * kResolvedOffsets + j)]);
    }
};

} // namespace

std::vector<double> level3LayeredCoverage(const forest::TreeModel& tree, const std::vector<TreeElementGpu>& elements,
                                          const std::vector<float>& coverage, double pixelWorld, int samplesPerPixel,
                                          const CrownOverlapLevel* crownTwigs) {
    static const ResolvedTwigProfile resolvedProfile;
    const int cells = kTreeDirAzimuth * kTreeDirCos;
    std::vector<double> out(static_cast<std::size_t>(cells), 0.0);
    const glm::dvec3 centre = tree.sphereCentre;
    const double radius = tree.sphereRadiusWorld + pixelWorld;
    const double step = pixelWorld / samplesPerPixel;
    const int n = static_cast<int>(std::ceil(2.0 * radius / step));
    std::vector<float> transmittance(static_cast<std::size_t>(n) * n);
    const double twigRadius = tree.cone.rimRadiusWorld;
    // glsl/lod/strip.vert: a twig at least a pixel wide is drawn resolved.
    const bool twigsResolved = twigRadius >= 0.5 * pixelWorld;
    const double tipReach = tree.cone.axialReachWorld; // l cos φ past the last cone's apex
    for (int k = 0; k < cells; ++k) {
        const int ia = k % kTreeDirAzimuth, ic = k / kTreeDirAzimuth;
        const double c = -1.0 + 2.0 * (ic + 0.5) / kTreeDirCos, sn = std::sqrt(std::max(0.0, 1.0 - c * c));
        const double az = 2.0 * 3.14159265358979323846 * (ia + 0.5) / kTreeDirAzimuth;
        const glm::dvec3 V(sn * std::cos(az), c, sn * std::sin(az));
        const glm::dvec3 h = std::abs(V.y) < 0.9 ? glm::dvec3(0, 1, 0) : glm::dvec3(1, 0, 0);
        const glm::dvec3 e1 = glm::normalize(glm::cross(h, V)), e2 = glm::cross(V, e1);
        std::fill(transmittance.begin(), transmittance.end(), 1.0f);
        // The unresolved twigs' alpha scale of this view and footprint (glsl/lod/strip.vert:
        // the direction's elevation and azimuth, the pixel over the twig radius; the same for
        // every twig).
        const double crownScale =
            crownTwigs ? crownOverlapScale(*crownTwigs, V, pixelWorld / std::max(twigRadius, 1e-30))
                       : 1.0;
        for (std::size_t i = 0; i < elements.size(); ++i) {
            const TreeElementGpu& e = elements[i];
            const bool wood = e.axisKind.w > 0.5f;
            const double ci = coverage[static_cast<std::size_t>(k) * elements.size() + i];
            if (!(ci > 0)) continue;
            const glm::dvec3 a = glm::dvec3(e.axisKind), p0 = glm::dvec3(e.baseLength) - centre;
            const double len = e.baseLength.w;
            const double r = wood ? e.params.x : twigRadius;
            const glm::dvec2 q0(glm::dot(p0, e1), glm::dot(p0, e2));
            glm::dvec2 along(glm::dot(a, e1), glm::dot(a, e2));
            const double alongLen = glm::length(along) * len;
            along = glm::length(along) > 1e-9 ? glm::normalize(along) : glm::dvec2(1, 0);
            const glm::dvec2 across(-along.y, along.x);
            // The strip as glsl/lod/strip.vert places it and its fragments cover it:
            //   wood: half width r + ½ pixel, no caps (segments of a branch abut), alpha the
            //     fraction of the pixel's width the branch covers (lod/needle_strip.frag);
            //   a resolved twig: half width R, from its base to the last cone's reach past
            //     the cylinder (l cos φ − dh/2), the chord profile (ResolvedTwigProfile) with
            //     the twig's union as its sum, no crown scale;
            //   an unresolved twig: half width ½ pixel, ends dilated alike, its union spread
            //     evenly (clamped to opaque), times the crown overlap scale.
            double hw, halfAlong, layer, drawnAlong = alongLen;
            if (wood) {
                hw = r + 0.5 * pixelWorld;
                halfAlong = 0.5 * alongLen;
                layer = 0;
            } else if (twigsResolved) {
                if (!(alongLen > 1e-9 * r)) continue; // end-on: the strip has no length to draw
                hw = r;
                drawnAlong = alongLen / len * (len + std::max(tipReach - 0.5 * e.params.y, 0.0));
                halfAlong = 0.5 * drawnAlong;
                layer = std::min(1.0, ci / (2.0 * hw * drawnAlong));
            } else {
                hw = 0.5 * pixelWorld;
                halfAlong = 0.5 * alongLen + hw;
                layer = crownScale * std::min(1.0, ci / (2.0 * hw * (alongLen + 2.0 * hw)));
            }
            const glm::dvec2 mid = q0 + along * (0.5 * drawnAlong);
            const double reach = halfAlong + hw;
            const int x0 = std::max(0, static_cast<int>((mid.x - reach + radius) / step));
            const int x1 = std::min(n - 1, static_cast<int>((mid.x + reach + radius) / step));
            const int y0 = std::max(0, static_cast<int>((mid.y - reach + radius) / step));
            const int y1 = std::min(n - 1, static_cast<int>((mid.y + reach + radius) / step));
            const double widthPixels = 2.0 * r / pixelWorld;
            for (int y = y0; y <= y1; ++y)
                for (int x = x0; x <= x1; ++x) {
                    const glm::dvec2 s = glm::dvec2(-radius + (x + 0.5) * step, -radius + (y + 0.5) * step) - mid;
                    const double u = glm::dot(s, across);
                    if (!(std::abs(glm::dot(s, along)) <= halfAlong && std::abs(u) <= hw)) continue;
                    double alpha = layer;
                    if (wood) {
                        const double d = u / pixelWorld;
                        alpha = std::clamp(std::min(d + 0.5 * widthPixels, 0.5) - std::max(d - 0.5 * widthPixels, -0.5), 0.0, 1.0);
                    } else if (twigsResolved) {
                        alpha = resolvedProfile.at(layer, u / hw);
                    }
                    transmittance[static_cast<std::size_t>(y) * n + x] *= static_cast<float>(1.0 - alpha);
                }
        }
        double covered = 0;
        for (float t : transmittance) covered += 1.0 - t;
        out[static_cast<std::size_t>(k)] = covered * step * step;
    }
    return out;
}

namespace {

constexpr int kClumpingSteps = 8; // glsl/lod/tree_opacity.comp, TREE_CLUMPING_STEPS

// Runs `program` (bound) over `invocations` in groups of `local`, results into a new buffer
// of `count` vec4 at binding 3, read back; with `extra`, also `extra->size()` floats written
// at binding 4.
std::vector<glm::vec4> dispatchRead(int invocations, int local, int count, std::vector<float>* extra = nullptr) {
    gl::Buffer out = gl::Buffer::create(), second = gl::Buffer::create();
    glNamedBufferStorage(out.id(), static_cast<GLsizeiptr>(std::max(count, 1) * sizeof(glm::vec4)), nullptr, 0);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 3, out.id());
    const std::size_t extraCount = extra ? std::max<std::size_t>(extra->size(), 1) : 1;
    glNamedBufferStorage(second.id(), static_cast<GLsizeiptr>(extraCount * sizeof(float)), nullptr, 0);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 4, second.id());
    glDispatchCompute(static_cast<GLuint>((invocations + local - 1) / local), 1, 1);
    glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT | GL_SHADER_STORAGE_BARRIER_BIT);
    std::vector<glm::vec4> result(static_cast<std::size_t>(count));
    glGetNamedBufferSubData(out.id(), 0, static_cast<GLsizeiptr>(count * sizeof(glm::vec4)), result.data());
    if (extra && !extra->empty())
        glGetNamedBufferSubData(second.id(), 0, static_cast<GLsizeiptr>(extra->size() * sizeof(float)), extra->data());
    return result;
}

void setOverlapUniforms(GLuint id, const TreeVolumeInputs& in) {
    const forest::NeedleParams& np = in.model->cone.params;
    const glm::vec4 needles(static_cast<float>(np.needlesPerCone), static_cast<float>(np.needleRadiusWorld),
                            static_cast<float>(np.needleLengthWorld), static_cast<float>(np.needleAngleRad));
    glProgramUniform4fv(id, glGetUniformLocation(id, "uNeedles"), 1, &needles.x);
    glProgramUniform1fv(id, glGetUniformLocation(id, "uConeUnion"), kConeUnionEntries, in.coneUnion.data());
    glProgramUniform1fv(id, glGetUniformLocation(id, "uTwigOverlap"), static_cast<GLsizei>(in.twigOverlap.size()),
                        in.twigOverlap.data());
}

void linearTexture(GLuint id, GLenum wrapS) {
    glTextureParameteri(id, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    glTextureParameteri(id, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glTextureParameteri(id, GL_TEXTURE_WRAP_S, static_cast<GLint>(wrapS));
    glTextureParameteri(id, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    glTextureParameteri(id, GL_TEXTURE_WRAP_R, GL_CLAMP_TO_EDGE);
}

gl::Texture2D directionTexture(const std::vector<glm::vec4>& cells) {
    gl::Texture2D t = gl::Texture2D::create();
    glTextureStorage2D(t.id(), 1, GL_RGBA32F, kTreeDirAzimuth, kTreeDirCos);
    glTextureSubImage2D(t.id(), 0, 0, 0, kTreeDirAzimuth, kTreeDirCos, GL_RGBA, GL_FLOAT, cells.data());
    linearTexture(t.id(), GL_REPEAT);
    return t;
}

gl::Texture3D densityTexture(const TreeVolumeGrid& grid) {
    gl::Texture3D t = gl::Texture3D::create();
    glTextureStorage3D(t.id(), 1, GL_RG32F, grid.size.x, grid.size.y, grid.size.z);
    glTextureSubImage3D(t.id(), 0, 0, 0, 0, grid.size.x, grid.size.y, grid.size.z, GL_RG, GL_FLOAT, grid.density.data());
    linearTexture(t.id(), GL_CLAMP_TO_EDGE);
    return t;
}

} // namespace

TreeVolumeTablePrograms::TreeVolumeTablePrograms(const gl::ShaderLibrary& shaders)
    : coverage(shaders.program({"lod/tree_coverage.comp"})), light(shaders.program({"lod/tree_light.comp"})),
      opacity(shaders.program({"lod/tree_opacity.comp"})) {}

TreeVolumeTables computeTreeVolumeTables(const TreeVolumeTablePrograms& programs, const TreeVolumeInputs& in) {
    const int dirCells = kTreeDirAzimuth * kTreeDirCos;
    const glm::ivec2 dirSize(kTreeDirAzimuth, kTreeDirCos);
    const bool verbose = std::getenv("CONIFER_LOD4_TIMING") != nullptr;
    auto now = [] { return std::chrono::steady_clock::now(); };
    auto ms = [&](auto a, auto b) { return std::chrono::duration<double, std::milli>(b - a).count(); };
    const auto t0 = now();
    const forest::TreeModel& m = *in.model;
    TreeVolumeTables p;
    const std::vector<TreeElementGpu> elements = treeElements(m);
    p.elements = static_cast<int>(elements.size());
    std::int64_t scratch = 0;
    const gl::Buffer elementBuffer = gl::staticBuffer(elements, scratch);
    const int count = static_cast<int>(elements.size());

    // 2. Coverage per direction, and each element's mean over the sphere.
    const GLuint cid = programs.coverage.id();
    setOverlapUniforms(cid, in);
    glProgramUniform1i(cid, glGetUniformLocation(cid, "uCount"), count);
    glProgramUniform2iv(cid, glGetUniformLocation(cid, "uDirSize"), 1, &dirSize.x);
    glUseProgram(cid);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 2, elementBuffer.id());
    glProgramUniform1i(cid, glGetUniformLocation(cid, "uMode"), 0);
    const std::vector<glm::vec4> sums = dispatchRead(dirCells, 64, dirCells);
    glProgramUniform1i(cid, glGetUniformLocation(cid, "uMode"), 1);
    std::vector<float> perDirection(static_cast<std::size_t>(count) * dirCells);
    const std::vector<glm::vec4> means = dispatchRead(count, 64, count, &perDirection);
    std::vector<float> meanCoverage(means.size());
    glm::dvec2 meanSum(0.0);
    for (std::size_t i = 0; i < means.size(); ++i) {
        meanCoverage[i] = means[i].x;
        meanSum[elements[i].axisKind.w > 0.5f ? 1 : 0] += means[i].x;
    }
    // G(V) = Σ C(V) / Σ C̄ (so that σ = ρ G integrates to Σ C(V)); the sky terms per
    // covered area.
    p.directionTable.resize(static_cast<std::size_t>(dirCells));
    for (int k = 0; k < dirCells; ++k) {
        const glm::vec4 s = sums[static_cast<std::size_t>(k)];
        p.directionTable[static_cast<std::size_t>(k)] =
            glm::vec4(meanSum.x > 0 ? s.x / meanSum.x : 0.0, s.x > 0 ? s.y / s.x : 0.5f,
                      meanSum.y > 0 ? s.z / meanSum.y : 0.0, s.z > 0 ? s.w / s.z : 0.5f);
    }
    // The opacity pass (step 5) reads the unclumped factors.
    const gl::Texture2D directions = directionTexture(p.directionTable);

    glFinish();
    const auto t1 = now();
    // 3. The density grid.
    p.grid = treeVolumeGrid(m, elements, meanCoverage);
    const gl::Texture3D density = densityTexture(p.grid);

    const auto t2 = now();
    // 4. The light table over a sample of the twigs and of the wood.
    std::vector<TreeElementGpu> sample;
    std::size_t twigs = 0;
    while (twigs < elements.size() && elements[twigs].axisKind.w < 0.5f) ++twigs;
    auto pick = [&](std::size_t first, std::size_t n, int most) {
        const std::size_t k = std::min<std::size_t>(n, static_cast<std::size_t>(most));
        for (std::size_t j = 0; j < k; ++j) sample.push_back(elements[first + (2 * j + 1) * n / (2 * k)]);
    };
    pick(0, twigs, kTreeLightTwigs);
    pick(twigs, elements.size() - twigs, kTreeLightWood);
    const gl::Buffer sampleBuffer = gl::staticBuffer(sample, scratch);
    const GLuint lid = programs.light.id();
    setOverlapUniforms(lid, in);
    const glm::ivec3 lightSize(kTreeLightView, kTreeLightLight, kTreeLightAzimuth);
    const int lightCells = lightSize.x * lightSize.y * lightSize.z;
    glProgramUniform1i(lid, glGetUniformLocation(lid, "uCount"), static_cast<int>(sample.size()));
    glProgramUniform3iv(lid, glGetUniformLocation(lid, "uSize"), 1, &lightSize.x);
    glProgramUniform1f(lid, glGetUniformLocation(lid, "uNeedleShininess"), in.needle.shininess);
    glProgramUniform1f(lid, glGetUniformLocation(lid, "uBarkShininess"), in.bark.shininess);
    glUseProgram(lid);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 2, sampleBuffer.id());
    p.lightTable = dispatchRead(lightCells, 32, lightCells);

    const auto t3 = now();
    // 5. The integrated coverage per direction, marched through the grid.
    const GLuint oid = programs.opacity.id();
    glProgramUniform2iv(oid, glGetUniformLocation(oid, "uDirSize"), 1, &dirSize.x);
    glProgramUniform3fv(oid, glGetUniformLocation(oid, "uGridMin"), 1, &p.grid.min.x);
    glProgramUniform3fv(oid, glGetUniformLocation(oid, "uGridMax"), 1, &p.grid.max.x);
    glProgramUniform1f(oid, glGetUniformLocation(oid, "uGridCell"), p.grid.cellWorld);
    const int rays = kTreeOpacityRays;
    glProgramUniform1i(oid, glGetUniformLocation(oid, "uRays"), rays);
    glUseProgram(oid);
    glBindTextureUnit(0, density.id());
    glBindTextureUnit(1, directions.id());
    // Per cell and row of rays, per factor Ω_j: (A(Ω_j), its twigs' part) (tree_opacity.comp),
    // summed over the rows here.
    const int rows = dirCells * rays;
    std::vector<float> rowSums(static_cast<std::size_t>(rows) * kClumpingSteps * 2);
    const std::vector<glm::vec4> rowResult = dispatchRead(rows, 16, rows, &rowSums);
    std::vector<double> scaled(static_cast<std::size_t>(dirCells) * kClumpingSteps * 2, 0.0);
    p.opacityTable.assign(static_cast<std::size_t>(dirCells), glm::vec4(0.0f));
    for (int k = 0; k < dirCells; ++k) {
        glm::dvec2 sum(0.0);
        for (int y = 0; y < rays; ++y) {
            const std::size_t row = static_cast<std::size_t>(k) * rays + y;
            sum += glm::dvec2(rowResult[row]);
            for (int i = 0; i < kClumpingSteps * 2; ++i)
                scaled[static_cast<std::size_t>(k) * kClumpingSteps * 2 + i] += rowSums[row * kClumpingSteps * 2 + i];
        }
        p.opacityTable[static_cast<std::size_t>(k)] =
            glm::vec4(static_cast<float>(sum.x), sum.x > 0 ? static_cast<float>(sum.y / sum.x) : 1.0f, 0.0f, 0.0f);
    }

    // 6. The clumping index: Ω(V) with the marched coverage A(Ω G) equal to level 3's
    // layered composite at lim3's pixel (interpolated in log Ω between the factors the
    // opacity pass tried, 2^((j - 4) / 2); clamped to their range).
    const auto t4 = now();
    p.layeredCoverage = level3LayeredCoverage(m, elements, perDirection, level4PixelWorld(m), 2, &in.crownTwigs);
    const auto t5 = now();
    p.clumping.assign(static_cast<std::size_t>(dirCells), 1.0f);
    for (int k = 0; k < dirCells; ++k) {
        std::array<double, kClumpingSteps> a{}, twig{};
        for (int j = 0; j < kClumpingSteps; ++j) {
            a[static_cast<std::size_t>(j)] = scaled[(static_cast<std::size_t>(k) * kClumpingSteps + j) * 2];
            twig[static_cast<std::size_t>(j)] = scaled[(static_cast<std::size_t>(k) * kClumpingSteps + j) * 2 + 1];
        }
        const double target = p.layeredCoverage[static_cast<std::size_t>(k)];
        double logOmega = 0.5 * (kClumpingSteps - 1 - 4);
        if (target <= a[0]) logOmega = -2.0;
        for (int j = 0; j + 1 < kClumpingSteps; ++j)
            if (target > a[j] && target <= a[j + 1])
                logOmega = 0.5 * (j - 4) + 0.5 * (target - a[j]) / std::max(1e-30, double(a[j + 1] - a[j]));
        p.clumping[static_cast<std::size_t>(k)] = static_cast<float>(std::exp2(logOmega));
        // A(Ω G): the target where Ω is inside the tried range, else the nearest end's.
        const double x = std::clamp(2.0 * logOmega + 4.0, 0.0, kClumpingSteps - 1.0);
        const int j = std::min(static_cast<int>(x), kClumpingSteps - 2);
        const double area = a[j] + (x - j) * (a[j + 1] - a[j]);
        p.opacityTable[static_cast<std::size_t>(k)].x = static_cast<float>(area);
        // The twigs' share of A(Ω G) (the integrated tree's light, tree_volume.frag), as the
        // march with Ω G_twig takes it: at Ω = 1 the paper_5_2_204 pine's small trees took
        // 8-9 % less light per covered area than marched (Ω on the twigs only moves the share).
        const double twigArea = twig[j] + (x - j) * (twig[j + 1] - twig[j]);
        if (area > 0) p.opacityTable[static_cast<std::size_t>(k)].y = static_cast<float>(std::clamp(twigArea / area, 0.0, 1.0));
        // The twigs' factor only (tree_opacity.comp): level 3's wood is drawn at its coverage.
        p.directionTable[static_cast<std::size_t>(k)].x *= p.clumping[static_cast<std::size_t>(k)];
    }
    const auto t6 = now();
    p.madeMs = ms(t0, t6);
    if (verbose)
        std::fprintf(stderr, "[lod4] tables: %zu elements, coverage %.0f ms, grid %.0f ms, light %.0f ms, opacity %.0f ms, "
                     "layered %.0f ms, clumping %.0f ms\n", elements.size(), ms(t0, t1), ms(t1, t2), ms(t2, t3),
                     ms(t3, t4), ms(t4, t5), ms(t5, t6));
    glBindTextureUnit(0, 0);
    glBindTextureUnit(1, 0);
    glUseProgram(0);
    return p;
}

TreeVolumePass::TreeVolumePass(const gl::ShaderLibrary& shaders, const std::vector<TreeVolumeInputs>& inputs,
                               const PassVariant& variant, TreeVolumeTableCache* cache) {
    program_ = shaders.program({"lod/tree_volume.vert", "lod/tree_volume.frag"}, variant.defines(lodItemDefines()));
    lodDraw_ = glGetUniformLocation(program_.id(), "uLodDraw");
    proxyProgram_ = shaders.program({"lod/tree_proxy.comp"}, variant.defines());
    proxyFirst_ = glGetUniformLocation(proxyProgram_.id(), "uFirstSlot");
    proxySplat_ = glGetUniformLocation(proxyProgram_.id(), "uSplat");
    proxySplatSize_ = glGetUniformLocation(proxyProgram_.id(), "uSplatSize");
    glProgramUniform1i(proxyProgram_.id(), proxySplat_, 0);
    proxyCount_ = gl::dynamicBuffer(16);
    if (!variant.shadowCaster) {
        splatProgram_ = shaders.program({"lod/tree_splat.vert", "lod/tree_splat.frag"});
        splatSize_ = glGetUniformLocation(splatProgram_.id(), "uSplatSize");
        splatBox_ = gl::dynamicBuffer(4 * sizeof(std::uint32_t));
    }
    const int dirCells = kTreeDirAzimuth * kTreeDirCos;
    const int lightCells = kTreeLightView * kTreeLightLight * kTreeLightAzimuth;

    // The tables: from the cache (computed there once per process and key), else here.
    std::vector<TreeVolumeTables> own;
    std::vector<const TreeVolumeTables*> tables;
    if (cache) {
        tables = cache->get(shaders, inputs);
    } else if (!inputs.empty()) {
        const TreeVolumeTablePrograms programs(shaders);
        own.reserve(inputs.size());
        for (const TreeVolumeInputs& in : inputs) {
            own.push_back(computeTreeVolumeTables(programs, in));
            tables.push_back(&own.back());
        }
    }
    for (std::size_t i = 0; i < inputs.size(); ++i) {
        const auto start = std::chrono::steady_clock::now();
        const TreeVolumeInputs& in = inputs[i];
        const TreeVolumeTables& t = *tables[i];
        const forest::TreeModel& m = *in.model;
        TreeVolumePrototype p;
        p.needle = in.needle;
        p.bark = in.bark;
        p.sphere = glm::vec4(glm::vec3(m.sphereCentre), static_cast<float>(m.sphereRadiusWorld));
        p.grid = t.grid;
        p.crownHull = treeCrownHull(p.grid);
        p.directionTable = t.directionTable;
        p.opacityTable = t.opacityTable;
        p.layeredCoverage = t.layeredCoverage;
        p.clumping = t.clumping;
        p.density = densityTexture(p.grid);
        p.directions = directionTexture(p.directionTable);
        p.opacity = directionTexture(p.opacityTable);
        p.light = gl::Texture3D::create();
        glTextureStorage3D(p.light.id(), 1, GL_RGBA32F, kTreeLightView, kTreeLightLight, kTreeLightAzimuth);
        glTextureSubImage3D(p.light.id(), 0, 0, 0, 0, kTreeLightView, kTreeLightLight, kTreeLightAzimuth, GL_RGBA,
                            GL_FLOAT, t.lightTable.data());
        linearTexture(p.light.id(), GL_CLAMP_TO_EDGE);
        p.buildMs = t.madeMs + std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
        p.bytes = static_cast<std::int64_t>(p.grid.density.size() * sizeof(glm::vec2) +
                                            2 * dirCells * sizeof(glm::vec4) + lightCells * sizeof(glm::vec4));
        prototypes_.push_back(std::move(p));
    }
    // The fragments' march skips the blocks of the grid without density (glsl/lib/tree.glsl).
    std::vector<TreeOccupancy> occupancies;
    for (TreeVolumePrototype& p : prototypes_) {
        const TreeOccupancy o = treeOccupancy(p.grid);
        p.occupancyBlock = o.blockCells;
        p.occupancy = gl::Texture3D::create();
        glTextureStorage3D(p.occupancy.id(), 1, GL_R8, o.size.x, o.size.y, o.size.z);
        glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
        glTextureSubImage3D(p.occupancy.id(), 0, 0, 0, 0, o.size.x, o.size.y, o.size.z, GL_RED, GL_UNSIGNED_BYTE,
                            o.occupied.data());
        glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
        glTextureParameteri(p.occupancy.id(), GL_TEXTURE_MIN_FILTER, GL_NEAREST);
        glTextureParameteri(p.occupancy.id(), GL_TEXTURE_MAG_FILTER, GL_NEAREST);
        p.bytes += static_cast<std::int64_t>(o.occupied.size());
        occupancies.push_back(o);
    }
    std::vector<const std::vector<glm::vec4>*> lights;
    for (const TreeVolumeTables* t : tables) lights.push_back(&t->lightTable);
    if (!prototypes_.empty()) buildAtlases(occupancies, lights);
    glBindTextureUnit(0, 0);
    glBindTextureUnit(1, 0);
    glUseProgram(0);
}

std::int64_t TreeVolumePass::bytes() const {
    std::int64_t b = 0;
    for (const TreeVolumePrototype& p : prototypes_) b += p.bytes;
    return b + atlasBytes_;
}

void TreeVolumePass::reserveProxies(std::size_t slots) {
    if (slots <= proxySlots_) return; // grows only: a steady frame allocates nothing
    proxySlots_ = std::max<std::size_t>(slots, 2 * proxySlots_);
    proxies_ = gl::dynamicBuffer(static_cast<GLsizeiptr>(proxySlots_) * kTreeProxyBytes);
}

void TreeVolumePass::draw(int firstSlot, int count) {
    fitProxies(firstSlot, count);
    drawFitted(firstSlot, count);
}

void TreeVolumePass::fitProxies(int firstSlot, int count) {
    if (count <= 0) return;
    // The proxies of these trees, once each (lod/tree_proxy.comp), before their four vertices.
    reserveProxies(static_cast<std::size_t>(firstSlot) + static_cast<std::size_t>(count));
    const std::uint32_t n = static_cast<std::uint32_t>(count);
    glNamedBufferSubData(proxyCount_.id(), 0, sizeof n, &n);
    bindTables();
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, kTreeProxyCountBinding, proxyCount_.id());
    glProgramUniform1i(proxyProgram_.id(), proxyFirst_, firstSlot);
    if (splatting_) glBindTextureUnit(kTreeSplatDepthUnit, splatDepth_);
    glUseProgram(proxyProgram_.id());
    glDispatchCompute((n + 63) / 64, 1, 1);
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
    if (splatting_) glBindTextureUnit(kTreeSplatDepthUnit, 0); // the draws write that depth's framebuffer
}

void TreeVolumePass::drawFitted(int firstSlot, int count) {
    if (count <= 0) return;
    bindTables();
    if (lodDraw_ >= 0) glProgramUniform1i(program_.id(), lodDraw_, firstSlot);
    glDrawElementsInstancedBaseInstance(GL_TRIANGLES, 6 * count, GL_UNSIGNED_INT, nullptr, 1, static_cast<GLuint>(firstSlot));
}

void TreeVolumePass::fitProxiesIndirect(GLuint countBuffer, GLuint dispatchBuffer, GLintptr dispatchOffset,
                                        std::size_t slots) {
    reserveProxies(slots);
    bindTables();
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, kTreeProxyCountBinding, countBuffer);
    glProgramUniform1i(proxyProgram_.id(), proxyFirst_, 0);
    if (splatting_) glBindTextureUnit(kTreeSplatDepthUnit, splatDepth_);
    glUseProgram(proxyProgram_.id());
    glBindBuffer(GL_DISPATCH_INDIRECT_BUFFER, dispatchBuffer);
    glDispatchComputeIndirect(dispatchOffset);
    glBindBuffer(GL_DISPATCH_INDIRECT_BUFFER, 0);
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
    if (splatting_) glBindTextureUnit(kTreeSplatDepthUnit, 0); // the draws write that depth's framebuffer
}

void TreeVolumePass::beginSplats(int width, int height, GLuint depthTexture) {
    if (!splatProgram_ || width <= 0 || height <= 0 || depthTexture == 0) {
        endSplats();
        return;
    }
    const std::size_t pixels = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
    if (pixels > splatPixels_) {
        // Grown only; made zero (each frame's composite zeroes what it read).
        splatPixels_ = pixels;
        splats_ = gl::dynamicBuffer(static_cast<GLsizeiptr>(splatPixels_ * kTreeSplatWords * sizeof(std::uint32_t)));
        const std::uint32_t zero = 0;
        glClearNamedBufferData(splats_.id(), GL_R32UI, GL_RED_INTEGER, GL_UNSIGNED_INT, &zero);
    }
    // Another size needs no clear: each composite zeroes every word the fits wrote.
    splatWidth_ = width;
    splatHeight_ = height;
    splatDepth_ = depthTexture;
    // The box of pixels written: empty (min above max).
    const std::uint32_t box[4] = {0xffffffffu, 0xffffffffu, 0u, 0u};
    glNamedBufferSubData(splatBox_.id(), 0, sizeof box, box);
    glProgramUniform1i(proxyProgram_.id(), proxySplat_, 1);
    glProgramUniform2i(proxyProgram_.id(), proxySplatSize_, width, height);
    glProgramUniform2i(splatProgram_.id(), splatSize_, width, height);
    splatting_ = true;
}

void TreeVolumePass::endSplats() {
    glProgramUniform1i(proxyProgram_.id(), proxySplat_, 0);
    splatting_ = false;
}

void TreeVolumePass::compositeSplats(bool under) {
    if (!splatting_) return;
    // The fits' atomics before the composite's reads.
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
    const GLboolean depthTest = glIsEnabled(GL_DEPTH_TEST);
    glDisable(GL_DEPTH_TEST);
    glEnable(GL_BLEND);
    if (under) glBlendFunc(GL_ONE_MINUS_DST_ALPHA, GL_ONE);
    else glBlendFunc(GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, kTreeSplatBinding, splats_.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, kTreeSplatBoxBinding, splatBox_.id());
    glUseProgram(splatProgram_.id());
    glDrawArrays(GL_TRIANGLES, 0, 6);
    // Its zeroing before the next frame's fits.
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
    if (depthTest) glEnable(GL_DEPTH_TEST);
}

void TreeVolumePass::drawIndirect(GLintptr commandOffset) {
    bindTables();
    glDrawElementsIndirect(GL_TRIANGLES, GL_UNSIGNED_INT, reinterpret_cast<const void*>(commandOffset));
}

void TreeVolumePass::bindTables() {
    glUseProgram(program_.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, kTreeVolumeRecordBinding, records_.id());
    if (proxies_.id() != 0) glBindBufferBase(GL_SHADER_STORAGE_BUFFER, kTreeProxyBinding, proxies_.id());
    if (splatting_) {
        glBindBufferBase(GL_SHADER_STORAGE_BUFFER, kTreeSplatBinding, splats_.id());
        glBindBufferBase(GL_SHADER_STORAGE_BUFFER, kTreeSplatBoxBinding, splatBox_.id());
    }
    glBindTextureUnit(0, densityAtlas_.id());
    glBindTextureUnit(kTreeDensityMipUnit, densityMips_.id());
    glBindTextureUnit(1, directionAtlas_.id());
    glBindTextureUnit(2, opacityAtlas_.id());
    glBindTextureUnit(3, lightAtlas_.id());
    glBindTextureUnit(5, occupancyAtlas_.id()); // glsl/lod/tree_volume.glsl (unit 4 is sky occlusion's)
}

// Every prototype's tables in one texture per table (glsl/lod/tree_volume.glsl), so that a
// draw needs no state of its own prototype: the density grids side by side along x (in shelves
// along z past the driver's largest 3D texture), a zero cell between two (besides each grid's
// own empty border: trilinear filtering at a box's face reads zeros, as the grid's own texture
// clamped to its border did); the occupancy grids likewise (fetched, not filtered); the light tables along z, each between copies of its end
// rows (filtering at a node reads the node: no neighbour's rows); the direction and opacity
// tables one layer each. The per-prototype constants go to one record each.
void TreeVolumePass::buildAtlases(const std::vector<TreeOccupancy>& occupancies,
                                  const std::vector<const std::vector<glm::vec4>*>& lights) {
    const std::size_t n = prototypes_.size();
    GLint maxSize = 0, maxLayers = 0;
    glGetIntegerv(GL_MAX_3D_TEXTURE_SIZE, &maxSize);
    glGetIntegerv(GL_MAX_ARRAY_TEXTURE_LAYERS, &maxLayers);
    int shelfWidth = maxSize;
    // Tests: a narrower shelf, so that a few prototypes' grids take several shelves.
    if (const char* e = std::getenv("CONIFER_LOD4_ATLAS_SHELF"); e && std::atoi(e) > 0) shelfWidth = std::min(maxSize, std::atoi(e));
    // Shelves: the grids side by side along x, `gap` cells apart; a new shelf further along z
    // where the next grid would pass the driver's largest 3D texture.
    // Each grid starts at a multiple of `align` (and the extent is one), so that the density's
    // mips (below) average the cells of one grid only.
    auto roundUp = [](int v, int align) { return (v + align - 1) / align * align; };
    auto pack = [&](auto sizeOf, int gap, int align, glm::ivec3 first, std::vector<glm::ivec3>& at) {
        glm::ivec3 extent(0), cursor(first);
        int shelf = 0;
        for (std::size_t i = 0; i < n; ++i) {
            const glm::ivec3 size = sizeOf(i);
            if (cursor.x > first.x && cursor.x + size.x > shelfWidth) {
                cursor = glm::ivec3(first.x, first.y, roundUp(cursor.z + shelf + gap, align));
                shelf = 0;
            }
            at.push_back(cursor);
            extent = glm::max(extent, cursor + size);
            cursor.x = roundUp(cursor.x + size.x + gap, align);
            shelf = std::max(shelf, size.z);
        }
        extent += first; // as much empty beyond the last grids as before the first
        return glm::ivec3(roundUp(extent.x, align), roundUp(extent.y, align), roundUp(extent.z, align));
    };
    std::vector<glm::ivec3> densityAt, occupancyAt;
    const glm::ivec3 density = pack([&](std::size_t i) { return prototypes_[i].grid.size; }, kTreeDensityMipGap,
                                    1 << (kTreeDensityMips - 1), glm::ivec3(kTreeDensityMipGap), densityAt);
    const glm::ivec3 occupancy = pack([&](std::size_t i) { return occupancies[i].size; }, 0, 1, glm::ivec3(0), occupancyAt);
    const int lightRows = static_cast<int>(n) * (kTreeLightAzimuth + 2);
    const int layers = static_cast<int>(n);
    const int largest = std::max({density.x, density.y, density.z, occupancy.x, occupancy.y, occupancy.z, lightRows});
    if (largest > maxSize || layers > maxLayers)
        throw std::runtime_error("level 4: the tables of " + std::to_string(n) + " prototypes need a " +
                                 std::to_string(largest) + "-texel 3D texture and " + std::to_string(layers) +
                                 " array layers; the driver's limits are GL_MAX_3D_TEXTURE_SIZE " +
                                 std::to_string(maxSize) + ", GL_MAX_ARRAY_TEXTURE_LAYERS " +
                                 std::to_string(maxLayers) + " (fewer prototypes, or levels 1-3 only)");

    // The density atlas with kTreeDensityMips levels: level 0 the grids (sampled by
    // treeDensity through unit 0, whose GL_LINEAR minification reads level 0 only), levels
    // 1, 2, ... their 2^l-cell box averages (the footprint march, lib/tree.glsl, through a
    // view of the same storage with mip filtering on unit kTreeDensityMipUnit).
    // Each grid's levels from its own cells (treeDensityHalved needs its cell size), padded to
    // the alignment, at its offset / 2^level in the atlas' level.
    const int align = 1 << (kTreeDensityMips - 1);
    std::vector<std::vector<glm::vec2>> grids(n);
    std::vector<glm::ivec3> gridSizes(n);
    for (std::size_t i = 0; i < n; ++i) {
        const TreeVolumeGrid& g = prototypes_[i].grid;
        gridSizes[i] = glm::ivec3(roundUp(g.size.x, align), roundUp(g.size.y, align), roundUp(g.size.z, align));
        grids[i].assign(static_cast<std::size_t>(gridSizes[i].x) * gridSizes[i].y * gridSizes[i].z, glm::vec2(0.0f));
        for (int z = 0; z < g.size.z; ++z)
            for (int y = 0; y < g.size.y; ++y)
                for (int x = 0; x < g.size.x; ++x)
                    grids[i][(static_cast<std::size_t>(z) * gridSizes[i].y + y) * gridSizes[i].x + x] =
                        g.density[(static_cast<std::size_t>(z) * g.size.y + y) * g.size.x + x];
    }
    densityAtlas_ = gl::Texture3D::create();
    glTextureStorage3D(densityAtlas_.id(), kTreeDensityMips, GL_RG32F, density.x, density.y, density.z);
    std::size_t atlasTexels = 0;
    for (int level = 0; level < kTreeDensityMips; ++level) {
        const glm::ivec3 levelSize = density >> level;
        std::vector<glm::vec2> atlas(static_cast<std::size_t>(levelSize.x) * levelSize.y * levelSize.z, glm::vec2(0.0f));
        for (std::size_t i = 0; i < n; ++i) {
            const glm::ivec3 at = densityAt[i] >> level, size = gridSizes[i];
            for (int z = 0; z < size.z; ++z)
                for (int y = 0; y < size.y; ++y)
                    for (int x = 0; x < size.x; ++x)
                        atlas[(static_cast<std::size_t>(at.z + z) * levelSize.y + at.y + y) * levelSize.x + at.x + x] =
                            grids[i][(static_cast<std::size_t>(z) * size.y + y) * size.x + x];
            if (level + 1 < kTreeDensityMips) {
                grids[i] = treeDensityHalved(grids[i], size, double(prototypes_[i].grid.cellWorld) * (1 << level));
                gridSizes[i] = size / 2;
            }
        }
        glTextureSubImage3D(densityAtlas_.id(), level, 0, 0, 0, levelSize.x, levelSize.y, levelSize.z, GL_RG, GL_FLOAT,
                            atlas.data());
        atlasTexels += atlas.size();
    }
    linearTexture(densityAtlas_.id(), GL_CLAMP_TO_EDGE);
    glTextureParameteri(densityAtlas_.id(), GL_TEXTURE_MAX_LEVEL, kTreeDensityMips - 1);
    GLuint view = 0;
    glGenTextures(1, &view); // glTextureView needs a name that has no target yet
    glTextureView(view, GL_TEXTURE_3D, densityAtlas_.id(), GL_RG32F, 0, kTreeDensityMips, 0, 1);
    densityMips_ = gl::Texture3D(view);
    linearTexture(densityMips_.id(), GL_CLAMP_TO_EDGE);
    glTextureParameteri(densityMips_.id(), GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_NEAREST);
    occupancyAtlas_ = gl::Texture3D::create();
    glTextureStorage3D(occupancyAtlas_.id(), 1, GL_R8, occupancy.x, occupancy.y, occupancy.z);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    const std::vector<std::uint8_t> empty(static_cast<std::size_t>(occupancy.x) * occupancy.y * occupancy.z, 0);
    glTextureSubImage3D(occupancyAtlas_.id(), 0, 0, 0, 0, occupancy.x, occupancy.y, occupancy.z, GL_RED,
                        GL_UNSIGNED_BYTE, empty.data());
    glTextureParameteri(occupancyAtlas_.id(), GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTextureParameteri(occupancyAtlas_.id(), GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    lightAtlas_ = gl::Texture3D::create();
    glTextureStorage3D(lightAtlas_.id(), 1, GL_RGBA32F, kTreeLightView, kTreeLightLight, lightRows);
    linearTexture(lightAtlas_.id(), GL_CLAMP_TO_EDGE);
    directionAtlas_ = gl::Texture2DArray::create();
    opacityAtlas_ = gl::Texture2DArray::create();
    for (GLuint id : {directionAtlas_.id(), opacityAtlas_.id()}) {
        glTextureStorage3D(id, 1, GL_RGBA32F, kTreeDirAzimuth, kTreeDirCos, layers);
        linearTexture(id, GL_REPEAT); // repeating in azimuth (lib/tree.glsl treeDirectionCoord)
    }

    std::vector<TreeVolumeRecordGpu> records(n);
    const int slice = kTreeLightView * kTreeLightLight;
    for (std::size_t i = 0; i < n; ++i) {
        const TreeVolumePrototype& p = prototypes_[i];
        const TreeVolumeGrid& g = p.grid;
        const TreeOccupancy& o = occupancies[i];
        glTextureSubImage3D(occupancyAtlas_.id(), 0, occupancyAt[i].x, occupancyAt[i].y, occupancyAt[i].z, o.size.x, o.size.y, o.size.z, GL_RED,
                            GL_UNSIGNED_BYTE, o.occupied.data());
        const int layer = static_cast<int>(i);
        glTextureSubImage3D(directionAtlas_.id(), 0, 0, 0, layer, kTreeDirAzimuth, kTreeDirCos, 1, GL_RGBA, GL_FLOAT,
                            p.directionTable.data());
        glTextureSubImage3D(opacityAtlas_.id(), 0, 0, 0, layer, kTreeDirAzimuth, kTreeDirCos, 1, GL_RGBA, GL_FLOAT,
                            p.opacityTable.data());
        const int firstRow = layer * (kTreeLightAzimuth + 2) + 1;
        const std::vector<glm::vec4>& light = *lights[i];
        glTextureSubImage3D(lightAtlas_.id(), 0, 0, 0, firstRow - 1, kTreeLightView, kTreeLightLight, 1, GL_RGBA,
                            GL_FLOAT, light.data());
        glTextureSubImage3D(lightAtlas_.id(), 0, 0, 0, firstRow, kTreeLightView, kTreeLightLight, kTreeLightAzimuth,
                            GL_RGBA, GL_FLOAT, light.data());
        glTextureSubImage3D(lightAtlas_.id(), 0, 0, 0, firstRow + kTreeLightAzimuth, kTreeLightView, kTreeLightLight, 1,
                            GL_RGBA, GL_FLOAT, light.data() + static_cast<std::size_t>(slice) * (kTreeLightAzimuth - 1));

        TreeVolumeRecordGpu& r = records[i];
        r.gridMin = glm::vec4(g.min, g.cellWorld);
        r.gridMax = glm::vec4(g.max, 0.0f);
        // treeDensity's texture coordinate (p - min) / (max - min), per axis, on this grid's
        // texels of the atlas: (offset + size (p - min) / (max - min)) / atlas size, the same
        // affine map as (p - atlasMin) / (atlasMax - atlasMin).
        const glm::dvec3 extent = glm::dvec3(g.max) - glm::dvec3(g.min);
        const glm::dvec3 texel = extent / glm::dvec3(g.size);
        const glm::dvec3 offset(densityAt[i]);
        const glm::dvec3 atlasMin = glm::dvec3(g.min) - offset * texel;
        r.atlasMin = glm::vec4(glm::vec3(atlasMin), 0.0f);
        r.atlasMax = glm::vec4(glm::vec3(atlasMin + texel * glm::dvec3(density)), 0.0f);
        r.sphere = p.sphere;
        r.needleDiffuse = glm::vec4(p.needle.diffuse, 0.0f);
        r.needleSpecular = glm::vec4(p.needle.specular, 0.0f);
        r.barkDiffuse = glm::vec4(p.bark.diffuse, 0.0f);
        r.barkSpecular = glm::vec4(p.bark.specular, 0.0f);
        r.occupancy = glm::ivec4(occupancyAt[i], p.occupancyBlock);
        r.blocks = glm::ivec4(o.size, layer);
        r.light = glm::vec4(static_cast<float>(firstRow), static_cast<float>(lightRows), static_cast<float>(kTreeLightAzimuth), 0.0f);
        for (int k = 0; k < kTreeCrownRings / 2; ++k)
            r.crownRings[static_cast<std::size_t>(k)] = glm::vec4(p.crownHull.rings[static_cast<std::size_t>(2 * k)], p.crownHull.rings[static_cast<std::size_t>(2 * k + 1)]);
    }
    glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
    std::int64_t recordBytes = 0;
    records_ = gl::staticBuffer(records, recordBytes);
    atlasBytes_ = static_cast<std::int64_t>(atlasTexels * sizeof(glm::vec2) + empty.size() +
                                            static_cast<std::size_t>(slice) * lightRows * sizeof(glm::vec4) +
                                            2u * kTreeDirAzimuth * kTreeDirCos * layers * sizeof(glm::vec4) +
                                            recordBytes);
}

} // namespace conifer::render
