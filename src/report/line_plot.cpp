// write_plot(LinePlot) and write_plot(PlotGrid): per panel bands first, then lines and markers,
// clipped to the frame, with a legend.
#include "report/plot.h"

#ifndef HRSSM_NO_MEDIA  // -DHRSSM_MEDIA=OFF defines it: no cairo in this build

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "report/canvas.h"

namespace hrssm::report {
namespace {

constexpr double kLegendFont = 12.0;

void check_series(const LineSeries& s) {
  const bool band = !s.lower.empty() || !s.upper.empty();
  if (s.x.size() != s.y.size() || (band && (s.lower.size() != s.x.size() ||
                                            s.upper.size() != s.x.size()))) {
    throw std::invalid_argument("series '" + s.label + "' has x, y and band of different lengths");
  }
  if (s.marker_x.size() != s.marker_y.size()) {
    throw std::invalid_argument("series '" + s.label + "' has markers of different lengths");
  }
}

Rgb colour_of(const LineSeries& s, std::size_t position) {
  return series_colour(s.colour >= 0 ? static_cast<std::size_t>(s.colour) : position);
}

struct Extent {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  void add(const std::vector<double>& values) {
    for (double v : values) {
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
  }
  AxisTicks axis() const { return lo <= hi ? nice_axis(lo, hi) : nice_axis(0.0, 1.0); }
};

struct PlotAxes {
  Frame frame;
  AxisTicks x, y;
  double px(double value) const { return to_pixel(x, value, frame.left, frame.right); }
  double py(double value) const { return to_pixel(y, value, frame.bottom, frame.top); }
};

PlotAxes axes_of(const LinePlot& plot, const Frame& frame) {
  Extent x, y;
  for (const auto& s : plot.series) {
    x.add(s.x);
    x.add(s.marker_x);
    y.add(s.y);
    y.add(s.lower);
    y.add(s.upper);
    y.add(s.marker_y);
  }
  return {frame, x.axis(), y.axis()};
}

void draw_band(cairo_t* cr, const PlotAxes& axes, const LineSeries& s, Rgb colour) {
  if (s.lower.empty()) return;
  for (std::size_t i = 0; i < s.x.size(); ++i) {
    cairo_line_to(cr, axes.px(s.x[i]), axes.py(s.upper[i]));
  }
  for (std::size_t i = s.x.size(); i-- > 0;) {
    cairo_line_to(cr, axes.px(s.x[i]), axes.py(s.lower[i]));
  }
  cairo_close_path(cr);
  set_colour(cr, colour, 0.22);
  cairo_fill(cr);
}

void draw_line(cairo_t* cr, const PlotAxes& axes, const LineSeries& s, Rgb colour) {
  for (std::size_t i = 0; i < s.x.size(); ++i) cairo_line_to(cr, axes.px(s.x[i]), axes.py(s.y[i]));
  set_colour(cr, colour);
  cairo_set_line_width(cr, 2.0);
  cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
  cairo_stroke(cr);
  for (std::size_t i = 0; i < s.marker_x.size(); ++i) {
    cairo_new_sub_path(cr);
    cairo_arc(cr, axes.px(s.marker_x[i]), axes.py(s.marker_y[i]), 3.2, 0.0, 2 * M_PI);
  }
  cairo_fill(cr);
}

void draw_series(cairo_t* cr, const PlotAxes& axes, const std::vector<LineSeries>& series) {
  cairo_save(cr);
  const Frame& f = axes.frame;
  // Markers on the frame's edge stay whole.
  cairo_rectangle(cr, f.left - 4.0, f.top - 4.0, f.right - f.left + 8.0, f.bottom - f.top + 8.0);
  cairo_clip(cr);
  for (std::size_t i = 0; i < series.size(); ++i) draw_band(cr, axes, series[i], colour_of(series[i], i));
  for (std::size_t i = 0; i < series.size(); ++i) draw_line(cr, axes, series[i], colour_of(series[i], i));
  cairo_restore(cr);
}

// A boxed legend in a corner of the frame: a colour swatch and the label per series, then the
// note in grey.
void draw_legend(cairo_t* cr, const Frame& frame, const LinePlot& plot) {
  const auto& series = plot.series;
  if (series.empty()) return;
  double widest = 0.0;
  for (const auto& s : series) widest = std::max(widest, text_width(cr, s.label, kLegendFont) + 36.0);
  const bool note = !plot.legend_note.empty();
  if (note) widest = std::max(widest, text_width(cr, plot.legend_note, kLegendFont - 1.0) + 8.0);
  const double row = 18.0;
  const double width = widest + 8.0, height = row * (series.size() + (note ? 1 : 0)) + 8.0;
  const bool right = plot.legend == Corner::top_right || plot.legend == Corner::bottom_right;
  const bool bottom = plot.legend == Corner::bottom_left || plot.legend == Corner::bottom_right;
  const double left = right ? frame.right - 10.0 - width : frame.left + 10.0;
  const double top = bottom ? frame.bottom - 10.0 - height : frame.top + 10.0;
  cairo_rectangle(cr, left, top, width, height);
  cairo_set_source_rgba(cr, 1.0, 1.0, 1.0, 0.85);
  cairo_fill_preserve(cr);
  set_colour(cr, {0.7, 0.7, 0.7});
  cairo_set_line_width(cr, 1.0);
  cairo_stroke(cr);
  for (std::size_t i = 0; i < series.size(); ++i) {
    const double y = top + 4.0 + row * (i + 0.5);
    set_colour(cr, colour_of(series[i], i));
    cairo_set_line_width(cr, 3.0);
    cairo_move_to(cr, left + 8.0, y);
    cairo_line_to(cr, left + 30.0, y);
    cairo_stroke(cr);
    set_colour(cr, kInk);
    draw_text(cr, series[i].label, left + 36.0, y, Align::start, Align::centre, kLegendFont);
  }
  if (note) {
    set_colour(cr, {0.35, 0.35, 0.35});
    draw_text(cr, plot.legend_note, left + 8.0, top + 4.0 + row * (series.size() + 0.5), Align::start,
              Align::centre, kLegendFont - 1.0);
  }
}

void draw_panel(cairo_t* cr, const LinePlot& plot, const Cell& cell, bool legend) {
  for (const auto& s : plot.series) check_series(s);
  const PlotAxes axes = axes_of(plot, frame_in(cell));
  draw_y_axis(cr, axes.frame, axes.y);
  draw_x_axis(cr, axes.frame, axes.x);
  draw_series(cr, axes, plot.series);
  if (legend) draw_legend(cr, axes.frame, plot);
  draw_labels(cr, cell, axes.frame, plot.title, plot.x_label, plot.y_label);
}

}  // namespace

void write_plot(const LinePlot& plot, const std::filesystem::path& path, PlotSize size) {
  for (const auto& s : plot.series) check_series(s);
  Canvas canvas(path, size);
  draw_panel(canvas.cr(), plot, canvas.whole(), true);
  canvas.finish();
}

void write_plot(const PlotGrid& grid, const std::filesystem::path& path, PlotSize panel_size) {
  if (grid.panels.empty() || grid.columns < 1) throw std::invalid_argument("a plot grid needs panels and columns");
  const int columns = std::min<int>(grid.columns, static_cast<int>(grid.panels.size()));
  const int rows = (static_cast<int>(grid.panels.size()) + columns - 1) / columns;
  Canvas canvas(path, {panel_size.width * columns, panel_size.height * rows});
  for (std::size_t i = 0; i < grid.panels.size(); ++i) {
    const Cell cell{double(panel_size.width * (static_cast<int>(i) % columns)),
                    double(panel_size.height * (static_cast<int>(i) / columns)), double(panel_size.width),
                    double(panel_size.height)};
    draw_panel(canvas.cr(), grid.panels[i], cell, i == 0);
  }
  canvas.finish();
}

}  // namespace hrssm::report

#endif  // HRSSM_NO_MEDIA (canvas.cpp then defines write_plot)
