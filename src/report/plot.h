// Line plots with shaded bands (learning curves, performance profiles), grids of them (one
// panel per task), bar charts (wall-clock) and interval charts (aggregate scores with their
// confidence intervals, rliable's style), written as PNG or SVG (chosen by the file's
// extension, .png or .svg) at a given size in pixels.
// Series take their colours from a fixed colour-blind-safe palette (Okabe and Ito): the
// series' `colour` index when set, else its position.
#pragma once

#include <cstddef>
#include <filesystem>
#include <optional>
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
// marker_x/marker_y, when given, are drawn as dots (the points that are measurements).
struct LineSeries {
  std::string label;
  std::vector<double> x, y;
  std::vector<double> lower, upper;
  std::vector<double> marker_x, marker_y;
  int colour = -1;  // palette index; -1: the series' position
};

enum class Corner { top_left, top_right, bottom_left, bottom_right };

struct LinePlot {
  std::string title, x_label, y_label;
  std::vector<LineSeries> series;
  std::string legend_note;  // a last legend line without a swatch (what the band is)
  Corner legend = Corner::top_left;
};

// Panels in rows of `columns`, each panel_size pixels, the legend drawn on the first panel only
// (give the same label the same colour index in every panel).
struct PlotGrid {
  std::vector<LinePlot> panels;
  int columns = 3;
};

// One bar; an error > 0 is drawn as a whisker from value - error to value + error.
struct Bar {
  std::string label;
  double value = 0.0;
  double error = 0.0;
  int colour = -1;  // palette index; -1: the bar's position
};

struct BarChart {
  std::string title, y_label;
  std::vector<Bar> bars;
};

// One horizontal interval per row: a bar from lower to upper with a tick at the point; a row
// without an interval is a dot at its point.
struct IntervalRow {
  std::string label;
  double point = 0.0, lower = 0.0, upper = 0.0;
  bool has_interval = true;
  int colour = -1;
};

struct IntervalPanel {
  std::string title;
  std::vector<IntervalRow> rows;
  std::optional<double> axis_lo, axis_hi;  // a fixed axis range (probabilities: 0 to 1)
};

// Panels side by side sharing the rows' labels (taken from the first panel), a note below.
struct IntervalChart {
  std::string x_label, note;
  std::vector<IntervalPanel> panels;
};

// Throws hrssm::UsageError for an extension other than .png/.svg, std::runtime_error when the
// file cannot be written, std::invalid_argument for series of mismatched lengths.
void write_plot(const LinePlot& plot, const std::filesystem::path& path, PlotSize size = {});
void write_plot(const BarChart& chart, const std::filesystem::path& path, PlotSize size = {});
void write_plot(const IntervalChart& chart, const std::filesystem::path& path, PlotSize size = {});
// `panel_size` is one panel's; the image is columns x rows panels.
void write_plot(const PlotGrid& grid, const std::filesystem::path& path, PlotSize panel_size = {});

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
