// write_plot(LinePlot): bands first, then lines, clipped to the frame, with a legend.
#include "report/plot.h"

#ifndef HRSSM_NO_MEDIA  // -DHRSSM_MEDIA=OFF defines it: no cairo in this build

#include <algorithm>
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
    y.add(s.y);
    y.add(s.lower);
    y.add(s.upper);
  }
  return {frame, x.axis(), y.axis()};
}

void draw_x_axis(cairo_t* cr, const PlotAxes& axes) {
  set_colour(cr, kInk);
  cairo_set_line_width(cr, 1.0);
  for (std::size_t i = 0; i < axes.x.values.size(); ++i) {
    const double px = axes.px(axes.x.values[i]);
    cairo_move_to(cr, px, axes.frame.bottom);
    cairo_line_to(cr, px, axes.frame.bottom + 5.0);
    cairo_stroke(cr);
    draw_text(cr, axes.x.labels[i], px, axes.frame.bottom + 8.0, Align::centre, Align::start,
              kTickFont);
  }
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
}

void draw_series(cairo_t* cr, const PlotAxes& axes, const std::vector<LineSeries>& series) {
  cairo_save(cr);
  const Frame& f = axes.frame;
  cairo_rectangle(cr, f.left, f.top, f.right - f.left, f.bottom - f.top);
  cairo_clip(cr);
  for (std::size_t i = 0; i < series.size(); ++i) draw_band(cr, axes, series[i], series_colour(i));
  for (std::size_t i = 0; i < series.size(); ++i) draw_line(cr, axes, series[i], series_colour(i));
  cairo_restore(cr);
}

// A boxed legend in the frame's top-left corner: a colour swatch and the label per series.
void draw_legend(cairo_t* cr, const Frame& frame, const std::vector<LineSeries>& series) {
  if (series.empty()) return;
  double widest = 0.0;
  for (const auto& s : series) widest = std::max(widest, text_width(cr, s.label, kLegendFont));
  const double row = 18.0, left = frame.left + 10.0, top = frame.top + 10.0;
  cairo_rectangle(cr, left, top, widest + 44.0, row * series.size() + 8.0);
  cairo_set_source_rgba(cr, 1.0, 1.0, 1.0, 0.85);
  cairo_fill_preserve(cr);
  set_colour(cr, {0.7, 0.7, 0.7});
  cairo_set_line_width(cr, 1.0);
  cairo_stroke(cr);
  for (std::size_t i = 0; i < series.size(); ++i) {
    const double y = top + 4.0 + row * (i + 0.5);
    set_colour(cr, series_colour(i));
    cairo_set_line_width(cr, 3.0);
    cairo_move_to(cr, left + 8.0, y);
    cairo_line_to(cr, left + 30.0, y);
    cairo_stroke(cr);
    set_colour(cr, kInk);
    draw_text(cr, series[i].label, left + 36.0, y, Align::start, Align::centre, kLegendFont);
  }
}

}  // namespace

void write_plot(const LinePlot& plot, const std::filesystem::path& path, PlotSize size) {
  for (const auto& s : plot.series) check_series(s);
  Canvas canvas(path, size);
  const PlotAxes axes = axes_of(plot, canvas.plot_frame());
  draw_y_axis(canvas.cr(), axes.frame, axes.y);
  draw_x_axis(canvas.cr(), axes);
  draw_series(canvas.cr(), axes, plot.series);
  draw_legend(canvas.cr(), axes.frame, plot.series);
  draw_labels(canvas, axes.frame, plot.title, plot.x_label, plot.y_label);
  canvas.finish();
}

}  // namespace hrssm::report

#endif  // HRSSM_NO_MEDIA (canvas.cpp then defines write_plot)
