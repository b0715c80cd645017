// Line plots with shaded bands (learning curves) and bar charts (wall-clock), written as PNG or
// SVG (chosen by the file's extension, .png or .svg) at a given size in pixels.
// Series take their colours in order from a fixed colour-blind-safe palette (Okabe and Ito).
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

namespace hrssm::report {

struct Rgb {
  double r = 0.0, g = 0.0, b = 0.0;  // each in [0, 1]
};

// The colour of the index-th series; the palette repeats after palette_size() colours.
Rgb series_colour(std::size_t index);
std::size_t palette_size();

struct PlotSize {
  int width = 800;
  int height = 500;
};

// One line; lower/upper, when given, must be as long as x and y and are drawn as a band.
struct LineSeries {
  std::string label;
  std::vector<double> x, y;
  std::vector<double> lower, upper;
};

struct LinePlot {
  std::string title, x_label, y_label;
  std::vector<LineSeries> series;
};

// One bar; an error > 0 is drawn as a whisker from value - error to value + error.
struct Bar {
  std::string label;
  double value = 0.0;
  double error = 0.0;
};

struct BarChart {
  std::string title, y_label;
  std::vector<Bar> bars;
};

// Throws hrssm::UsageError for an extension other than .png/.svg, std::runtime_error when the
// file cannot be written, std::invalid_argument for series of mismatched lengths.
void write_plot(const LinePlot& plot, const std::filesystem::path& path, PlotSize size = {});
void write_plot(const BarChart& chart, const std::filesystem::path& path, PlotSize size = {});

// An axis from `lo` to `hi` widened to multiples of a round step (1, 2 or 5 times a power of
// ten) giving about `target_ticks` intervals, with its tick labels: numbers of 10^4 and more are
// written in k, of 10^6 and more in M (one unit for the whole axis), trailing zeros dropped.
struct AxisTicks {
  double lo = 0.0, hi = 1.0, step = 0.2;
  std::vector<double> values;
  std::vector<std::string> labels;
};
AxisTicks nice_axis(double lo, double hi, int target_ticks = 5);

}  // namespace hrssm::report
