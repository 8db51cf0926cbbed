#pragma once
// Plots a person can open, drawn without any plotting library into an image::LinearImage:
// axes with ticks and numbers, lines, markers, a legend, all text in a built-in 5x7 bitmap
// font (digits, A-Z, a little punctuation; lower case is drawn as upper case). No GL.
#include "image/image_file.hpp"

#include <string>
#include <vector>

namespace conifer::bench {

struct Rgb {
    float r = 0, g = 0, b = 0; // linear
};

// Pixel drawing on a linear RGBA image (alpha 1), origin top left.
class Canvas {
public:
    Canvas(int width, int height, Rgb background = {1, 1, 1});
    void set(int x, int y, Rgb c);              // ignores pixels outside
    void line(double x0, double y0, double x1, double y1, Rgb c, int thickness = 1);
    void disc(double cx, double cy, double radius, Rgb c);
    // Text with its top-left corner at (x, y); each font pixel is `scale` x `scale`.
    void text(int x, int y, const std::string& s, Rgb c, int scale = 1);
    static int textWidth(const std::string& s, int scale = 1); // 6 * scale per character
    static int textHeight(int scale = 1) { return 7 * scale; }
    const image::LinearImage& image() const { return image_; }

private:
    image::LinearImage image_;
};

// The 7 rows of a glyph, 5 bits each (bit 4 = leftmost column); '?' for unknown characters.
const unsigned char* glyphRows(char c);

struct Axis {
    std::string label;
    double min = 0, max = 1; // data range shown
    bool logarithmic = false;
};

// Tick values inside [min, max]: 1-2-5 steps (linear, about `target` of them) or powers of
// ten, with 2 and 5 between them when the range spans under two decades, and linear 1-2-5
// steps under one decade (log).
std::vector<double> axisTicks(const Axis& axis, int target = 6);
// A range holding `values` (finite ones; log: positive ones) with a margin of 5 %; a single
// value or none gives a unit-wide (log: a decade-wide) range around it.
Axis fitAxis(std::string label, const std::vector<double>& values, bool logarithmic);
// Tick label: whole numbers in full below 1e7 ("1000"), else 3 significant digits ("0.025").
std::string tickLabel(double v);

struct Series {
    std::string name;
    Rgb color;
    std::vector<double> x, y;
    bool lines = true;
    bool markers = true;
};

struct PlotSpec {
    std::string title;
    Axis x, y;
    std::vector<Series> series;
    std::vector<std::string> notes; // small lines under the title
    int width = 800, height = 500;
};

// The plotting area inside the margins, and data -> pixel mapping.
struct PlotFrame {
    int left = 0, top = 0, right = 0, bottom = 0; // pixel bounds of the data area
    Axis x, y;
    double toPixelX(double v) const;
    double toPixelY(double v) const;
};
PlotFrame plotFrame(const PlotSpec& spec);

image::LinearImage drawPlot(const PlotSpec& spec);

// The palette: distinct colours for up to 8 series (then repeats).
Rgb seriesColor(std::size_t i);

} // namespace conifer::bench
