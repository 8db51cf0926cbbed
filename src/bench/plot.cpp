#include "bench/plot.hpp"

#include <algorithm>
#include <cmath>
#include <utility>
#include <cstdio>
#include <limits>

namespace conifer::bench {

namespace {

struct Glyph {
    char c;
    unsigned char rows[7];
};

// A classic 5x7 font, row-major.
constexpr Glyph kFont[] = {
    {' ', {0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00}}, {'0', {0x0E, 0x11, 0x13, 0x15, 0x19, 0x11, 0x0E}},
    {'1', {0x04, 0x0C, 0x04, 0x04, 0x04, 0x04, 0x0E}}, {'2', {0x0E, 0x11, 0x01, 0x02, 0x04, 0x08, 0x1F}},
    {'3', {0x1F, 0x02, 0x04, 0x02, 0x01, 0x11, 0x0E}}, {'4', {0x02, 0x06, 0x0A, 0x12, 0x1F, 0x02, 0x02}},
    {'5', {0x1F, 0x10, 0x1E, 0x01, 0x01, 0x11, 0x0E}}, {'6', {0x06, 0x08, 0x10, 0x1E, 0x11, 0x11, 0x0E}},
    {'7', {0x1F, 0x01, 0x02, 0x04, 0x08, 0x08, 0x08}}, {'8', {0x0E, 0x11, 0x11, 0x0E, 0x11, 0x11, 0x0E}},
    {'9', {0x0E, 0x11, 0x11, 0x0F, 0x01, 0x02, 0x0C}}, {'A', {0x0E, 0x11, 0x11, 0x1F, 0x11, 0x11, 0x11}},
    {'B', {0x1E, 0x11, 0x11, 0x1E, 0x11, 0x11, 0x1E}}, {'C', {0x0E, 0x11, 0x10, 0x10, 0x10, 0x11, 0x0E}},
    {'D', {0x1C, 0x12, 0x11, 0x11, 0x11, 0x12, 0x1C}}, {'E', {0x1F, 0x10, 0x10, 0x1E, 0x10, 0x10, 0x1F}},
    {'F', {0x1F, 0x10, 0x10, 0x1E, 0x10, 0x10, 0x10}}, {'G', {0x0E, 0x11, 0x10, 0x17, 0x11, 0x11, 0x0F}},
    {'H', {0x11, 0x11, 0x11, 0x1F, 0x11, 0x11, 0x11}}, {'I', {0x0E, 0x04, 0x04, 0x04, 0x04, 0x04, 0x0E}},
    {'J', {0x07, 0x02, 0x02, 0x02, 0x02, 0x12, 0x0C}}, {'K', {0x11, 0x12, 0x14, 0x18, 0x14, 0x12, 0x11}},
    {'L', {0x10, 0x10, 0x10, 0x10, 0x10, 0x10, 0x1F}}, {'M', {0x11, 0x1B, 0x15, 0x15, 0x11, 0x11, 0x11}},
    {'N', {0x11, 0x11, 0x19, 0x15, 0x13, 0x11, 0x11}}, {'O', {0x0E, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0E}},
    {'P', {0x1E, 0x11, 0x11, 0x1E, 0x10, 0x10, 0x10}}, {'Q', {0x0E, 0x11, 0x11, 0x11, 0x15, 0x12, 0x0D}},
    {'R', {0x1E, 0x11, 0x11, 0x1E, 0x14, 0x12, 0x11}}, {'S', {0x0F, 0x10, 0x10, 0x0E, 0x01, 0x01, 0x1E}},
    {'T', {0x1F, 0x04, 0x04, 0x04, 0x04, 0x04, 0x04}}, {'U', {0x11, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0E}},
    {'V', {0x11, 0x11, 0x11, 0x11, 0x11, 0x0A, 0x04}}, {'W', {0x11, 0x11, 0x11, 0x15, 0x15, 0x15, 0x0A}},
    {'X', {0x11, 0x11, 0x0A, 0x04, 0x0A, 0x11, 0x11}}, {'Y', {0x11, 0x11, 0x11, 0x0A, 0x04, 0x04, 0x04}},
    {'Z', {0x1F, 0x01, 0x02, 0x04, 0x08, 0x10, 0x1F}}, {'.', {0x00, 0x00, 0x00, 0x00, 0x00, 0x0C, 0x0C}},
    {',', {0x00, 0x00, 0x00, 0x00, 0x0C, 0x04, 0x08}}, {'-', {0x00, 0x00, 0x00, 0x1F, 0x00, 0x00, 0x00}},
    {'+', {0x00, 0x04, 0x04, 0x1F, 0x04, 0x04, 0x00}}, {'/', {0x00, 0x01, 0x02, 0x04, 0x08, 0x10, 0x00}},
    {':', {0x00, 0x0C, 0x0C, 0x00, 0x0C, 0x0C, 0x00}}, {'(', {0x02, 0x04, 0x08, 0x08, 0x08, 0x04, 0x02}},
    {')', {0x08, 0x04, 0x02, 0x02, 0x02, 0x04, 0x08}}, {'%', {0x18, 0x19, 0x02, 0x04, 0x08, 0x13, 0x03}},
    {'=', {0x00, 0x00, 0x1F, 0x00, 0x1F, 0x00, 0x00}}, {'_', {0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x1F}},
    {'>', {0x08, 0x04, 0x02, 0x01, 0x02, 0x04, 0x08}}, {'<', {0x02, 0x04, 0x08, 0x10, 0x08, 0x04, 0x02}},
    {'[', {0x0E, 0x08, 0x08, 0x08, 0x08, 0x08, 0x0E}}, {']', {0x0E, 0x02, 0x02, 0x02, 0x02, 0x02, 0x0E}},
    {'\'', {0x0C, 0x04, 0x08, 0x00, 0x00, 0x00, 0x00}}, {'?', {0x0E, 0x11, 0x01, 0x02, 0x04, 0x00, 0x04}},
    {';', {0x00, 0x0C, 0x0C, 0x00, 0x0C, 0x04, 0x08}}, {'*', {0x00, 0x04, 0x15, 0x0E, 0x15, 0x04, 0x00}},
};

double axisT(const Axis& a, double v) {
    if (a.logarithmic) return (std::log10(v) - std::log10(a.min)) / (std::log10(a.max) - std::log10(a.min));
    return (v - a.min) / (a.max - a.min);
}

} // namespace

const unsigned char* glyphRows(char c) {
    if (c >= 'a' && c <= 'z') c = static_cast<char>(c - 'a' + 'A');
    for (const Glyph& g : kFont)
        if (g.c == c) return g.rows;
    return glyphRows('?');
}

Canvas::Canvas(int width, int height, Rgb bg) {
    image_.width = width;
    image_.height = height;
    image_.rgba.resize(static_cast<std::size_t>(width) * height * 4);
    for (std::size_t i = 0; i < image_.rgba.size(); i += 4) {
        image_.rgba[i] = bg.r;
        image_.rgba[i + 1] = bg.g;
        image_.rgba[i + 2] = bg.b;
        image_.rgba[i + 3] = 1;
    }
}

void Canvas::set(int x, int y, Rgb c) {
    if (x < 0 || y < 0 || x >= image_.width || y >= image_.height) return;
    float* p = image_.pixel(x, y);
    p[0] = c.r;
    p[1] = c.g;
    p[2] = c.b;
    p[3] = 1;
}

void Canvas::line(double x0, double y0, double x1, double y1, Rgb c, int thickness) {
    if (!std::isfinite(x0) || !std::isfinite(y0) || !std::isfinite(x1) || !std::isfinite(y1)) return;
    // Sample along the segment at under a pixel per step; a square brush gives the thickness.
    const double len = std::hypot(x1 - x0, y1 - y0);
    const int steps = std::max(1, static_cast<int>(std::ceil(len * 2)));
    const int lo = -(thickness - 1) / 2, hi = thickness / 2;
    for (int i = 0; i <= steps; ++i) {
        const double t = static_cast<double>(i) / steps;
        const int x = static_cast<int>(std::lround(x0 + t * (x1 - x0)));
        const int y = static_cast<int>(std::lround(y0 + t * (y1 - y0)));
        for (int dy = lo; dy <= hi; ++dy)
            for (int dx = lo; dx <= hi; ++dx) set(x + dx, y + dy, c);
    }
}

void Canvas::disc(double cx, double cy, double r, Rgb c) {
    if (!std::isfinite(cx) || !std::isfinite(cy)) return;
    for (int y = static_cast<int>(std::floor(cy - r)); y <= static_cast<int>(std::ceil(cy + r)); ++y)
        for (int x = static_cast<int>(std::floor(cx - r)); x <= static_cast<int>(std::ceil(cx + r)); ++x)
            if ((x - cx) * (x - cx) + (y - cy) * (y - cy) <= r * r) set(x, y, c);
}

void Canvas::text(int x, int y, const std::string& s, Rgb c, int scale) {
    for (std::size_t i = 0; i < s.size(); ++i) {
        const unsigned char* rows = glyphRows(s[i]);
        const int gx = x + static_cast<int>(i) * 6 * scale;
        for (int row = 0; row < 7; ++row)
            for (int col = 0; col < 5; ++col)
                if (rows[row] & (0x10 >> col))
                    for (int sy = 0; sy < scale; ++sy)
                        for (int sx = 0; sx < scale; ++sx) set(gx + col * scale + sx, y + row * scale + sy, c);
    }
}

int Canvas::textWidth(const std::string& s, int scale) { return static_cast<int>(s.size()) * 6 * scale; }

std::vector<double> axisTicks(const Axis& a, int target) {
    std::vector<double> ticks;
    if (!(a.max > a.min)) return ticks;
    if (a.logarithmic && std::log10(a.max / a.min) < 1.0) {
        // Under a decade, powers of ten leave at most one tick: linear 1-2-5 steps instead.
        Axis linear = a;
        linear.logarithmic = false;
        return axisTicks(linear, target);
    }
    if (a.logarithmic) {
        const int e0 = static_cast<int>(std::floor(std::log10(a.min))), e1 = static_cast<int>(std::ceil(std::log10(a.max)));
        const bool fine = std::log10(a.max / a.min) < 2.0; // under two decades: 1-2-5
        for (int e = e0; e <= e1; ++e)
            for (double m : fine ? std::vector<double>{1, 2, 5} : std::vector<double>{1}) {
                const double v = m * std::pow(10.0, e);
                if (v >= a.min * (1 - 1e-9) && v <= a.max * (1 + 1e-9)) ticks.push_back(v);
            }
        return ticks;
    }
    const double raw = (a.max - a.min) / std::max(1, target);
    const double mag = std::pow(10.0, std::floor(std::log10(raw)));
    double step = mag;
    for (double m : {1.0, 2.0, 5.0, 10.0})
        if (m * mag >= raw) {
            step = m * mag;
            break;
        }
    for (double v = std::ceil(a.min / step) * step; v <= a.max + step * 1e-9; v += step)
        ticks.push_back(std::abs(v) < step * 1e-9 ? 0.0 : v);
    return ticks;
}

Axis fitAxis(std::string label, const std::vector<double>& values, bool logarithmic) {
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (double v : values)
        if (std::isfinite(v) && (!logarithmic || v > 0)) {
            lo = std::min(lo, v);
            hi = std::max(hi, v);
        }
    Axis a;
    a.label = std::move(label);
    a.logarithmic = logarithmic;
    if (!std::isfinite(lo)) {
        a.min = logarithmic ? 1 : 0;
        a.max = logarithmic ? 10 : 1;
        return a;
    }
    if (logarithmic) {
        double l0 = std::log10(lo), l1 = std::log10(hi);
        if (l1 - l0 < 1e-9) { l0 -= 0.5; l1 += 0.5; }
        const double pad = 0.05 * (l1 - l0);
        a.min = std::pow(10.0, l0 - pad);
        a.max = std::pow(10.0, l1 + pad);
    } else {
        if (hi - lo < 1e-12 * std::max(1.0, std::abs(hi))) { lo -= 0.5; hi += 0.5; }
        const double pad = 0.05 * (hi - lo);
        a.min = lo - pad;
        a.max = hi + pad;
    }
    return a;
}

std::string tickLabel(double v) {
    char buf[32];
    // Whole numbers in full up to 10 million ("1000", not "1e+03"), else 3 significant digits.
    if (v == std::round(v) && std::abs(v) < 1e7) std::snprintf(buf, sizeof buf, "%.0f", v);
    else std::snprintf(buf, sizeof buf, "%.3g", v);
    return buf;
}

double PlotFrame::toPixelX(double v) const { return left + axisT(x, v) * (right - left); }
double PlotFrame::toPixelY(double v) const { return bottom - axisT(y, v) * (bottom - top); }

PlotFrame plotFrame(const PlotSpec& spec) {
    PlotFrame f;
    f.x = spec.x;
    f.y = spec.y;
    f.left = 80;
    f.right = spec.width - 20;
    f.top = 30 + 12 * static_cast<int>(spec.notes.size()) + 10;
    f.bottom = spec.height - 50;
    return f;
}

Rgb seriesColor(std::size_t i) {
    static const Rgb palette[] = {{0.80f, 0.05f, 0.02f}, {0.02f, 0.20f, 0.75f}, {0.05f, 0.45f, 0.05f},
                                  {0.60f, 0.20f, 0.00f}, {0.40f, 0.02f, 0.50f}, {0.00f, 0.40f, 0.40f},
                                  {0.55f, 0.45f, 0.00f}, {0.15f, 0.15f, 0.15f}};
    return palette[i % 8];
}

image::LinearImage drawPlot(const PlotSpec& spec) {
    Canvas c(spec.width, spec.height);
    const PlotFrame f = plotFrame(spec);
    const Rgb ink{0, 0, 0}, grid{0.8f, 0.8f, 0.8f}, grey{0.25f, 0.25f, 0.25f};
    c.text(f.left, 8, spec.title, ink, 2);
    for (std::size_t i = 0; i < spec.notes.size(); ++i) c.text(f.left, 30 + 12 * static_cast<int>(i), spec.notes[i], grey, 1);
    // Grid and ticks.
    for (double t : axisTicks(spec.x)) {
        const double px = f.toPixelX(t);
        c.line(px, f.top, px, f.bottom, grid);
        c.line(px, f.bottom, px, f.bottom + 5, ink);
        const std::string s = tickLabel(t);
        c.text(static_cast<int>(px) - Canvas::textWidth(s) / 2, f.bottom + 8, s, ink);
    }
    for (double t : axisTicks(spec.y)) {
        const double py = f.toPixelY(t);
        c.line(f.left, py, f.right, py, grid);
        c.line(f.left - 5, py, f.left, py, ink);
        const std::string s = tickLabel(t);
        c.text(f.left - 8 - Canvas::textWidth(s), static_cast<int>(py) - 3, s, ink);
    }
    c.line(f.left, f.bottom, f.right, f.bottom, ink);
    c.line(f.left, f.top, f.left, f.bottom, ink);
    c.text((f.left + f.right) / 2 - Canvas::textWidth(spec.x.label) / 2, f.bottom + 26, spec.x.label, ink);
    // The y label above the axis (the font has no vertical text).
    c.text(4, f.top - 12, spec.y.label, ink);
    // Legend inside the data area on a white box, in the corner (top right, top left, bottom
    // right, bottom left) over the fewest data points, so it hides none where it can; drawn
    // before the data, so that a point under it still shows.
    int legendWidth = 0, legendRows = 0;
    for (const Series& s : spec.series)
        if (!s.name.empty()) {
            legendWidth = std::max(legendWidth, Canvas::textWidth(s.name) + 30);
            ++legendRows;
        }
    const int boxWidth = legendWidth + 6, boxHeight = 6 + 12 * legendRows;
    auto pointsUnder = [&](int x0, int y0) {
        int n = 0;
        for (const Series& s : spec.series)
            for (std::size_t i = 0; i < std::min(s.x.size(), s.y.size()); ++i) {
                const double px = f.toPixelX(s.x[i]), py = f.toPixelY(s.y[i]);
                if (px >= x0 - 4 && px <= x0 + boxWidth + 4 && py >= y0 - 4 && py <= y0 + boxHeight + 4) ++n;
            }
        return n;
    };
    const int right = f.right - 2 - boxWidth, left = f.left + 4, top = f.top + 2, low = f.bottom - 4 - boxHeight;
    int boxX = right, boxY = top, fewest = pointsUnder(right, top);
    for (auto [x0, y0] : {std::pair{left, top}, std::pair{right, low}, std::pair{left, low}}) {
        const int n = pointsUnder(x0, y0);
        if (n < fewest) {
            fewest = n;
            boxX = x0;
            boxY = y0;
        }
    }
    if (legendRows > 0)
        for (int y = boxY; y < boxY + boxHeight; ++y)
            for (int x = boxX; x < boxX + boxWidth; ++x) c.set(x, y, {1, 1, 1});
    int ly = boxY + 4;
    for (const Series& s : spec.series) {
        if (s.name.empty()) continue;
        const int lx = boxX + boxWidth - 4 - Canvas::textWidth(s.name) - 24;
        if (s.lines) c.line(lx, ly + 3, lx + 16, ly + 3, s.color, 2);
        if (s.markers) c.disc(lx + 8, ly + 3, 3, s.color);
        c.text(lx + 22, ly, s.name, s.color);
        ly += 12;
    }
    // Data.
    for (const Series& s : spec.series) {
        const std::size_t n = std::min(s.x.size(), s.y.size());
        auto ok = [&](std::size_t i) {
            return std::isfinite(s.x[i]) && std::isfinite(s.y[i]) && (!spec.x.logarithmic || s.x[i] > 0) &&
                   (!spec.y.logarithmic || s.y[i] > 0);
        };
        if (s.lines)
            for (std::size_t i = 1; i < n; ++i)
                if (ok(i - 1) && ok(i))
                    c.line(f.toPixelX(s.x[i - 1]), f.toPixelY(s.y[i - 1]), f.toPixelX(s.x[i]), f.toPixelY(s.y[i]), s.color, 2);
        if (s.markers)
            for (std::size_t i = 0; i < n; ++i)
                if (ok(i)) c.disc(f.toPixelX(s.x[i]), f.toPixelY(s.y[i]), 4, s.color);
    }
    return c.image();
}

} // namespace conifer::bench
