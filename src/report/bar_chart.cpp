// write_plot(BarChart): one bar per entry from zero, each in its series colour, with its value
// above it and its label below it. write_plot(IntervalChart): horizontal interval bars, one
// panel per statistic, the rows' labels left of the first panel.
#include "report/plot.h"

#ifndef HRSSM_NO_MEDIA  // -DHRSSM_MEDIA=OFF defines it: no cairo in this build

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <fmt/format.h>

#include "report/canvas.h"

namespace hrssm::report {
namespace {

AxisTicks value_axis(const std::vector<Bar>& bars) {
  double lo = 0.0, hi = 0.0;
  for (const auto& bar : bars) {
    lo = std::min(lo, bar.value - bar.error);
    hi = std::max(hi, bar.value + bar.error);
  }
  return nice_axis(lo, hi);
}

// The largest font size (at most the tick size) at which `text` fits in `width`.
double fitting_font(cairo_t* cr, const std::string& text, double width) {
  const double full = text_width(cr, text, kTickFont);
  return full <= width ? kTickFont : std::max(6.0, kTickFont * width / full);
}

void draw_whisker(cairo_t* cr, double centre, double from, double to) {
  set_colour(cr, kInk);
  cairo_set_line_width(cr, 1.5);
  cairo_move_to(cr, centre, from);
  cairo_line_to(cr, centre, to);
  for (double y : {from, to}) {
    cairo_move_to(cr, centre - 5.0, y);
    cairo_line_to(cr, centre + 5.0, y);
  }
  cairo_stroke(cr);
}

void draw_bar(cairo_t* cr, const Frame& frame, const AxisTicks& y, const Bar& bar,
              std::size_t index, std::size_t count) {
  const double slot = (frame.right - frame.left) / count;
  const double left = frame.left + slot * (index + 0.2), width = slot * 0.6;
  const double centre = left + width / 2;
  const double zero = to_pixel(y, 0.0, frame.bottom, frame.top);
  const double top = to_pixel(y, bar.value, frame.bottom, frame.top);
  cairo_rectangle(cr, left, std::min(zero, top), width, std::abs(zero - top));
  set_colour(cr, series_colour(bar.colour >= 0 ? static_cast<std::size_t>(bar.colour) : index));
  cairo_fill(cr);
  double label_y = std::min(zero, top);
  if (bar.error > 0.0) {
    const double high = to_pixel(y, bar.value + bar.error, frame.bottom, frame.top);
    draw_whisker(cr, centre, to_pixel(y, bar.value - bar.error, frame.bottom, frame.top), high);
    label_y = std::min(label_y, high);
  }
  set_colour(cr, kInk);
  draw_text(cr, fmt::format("{:.3g}", bar.value), centre, label_y - 4.0, Align::centre,
            Align::end, kTickFont);
  draw_text(cr, bar.label, centre, frame.bottom + 8.0, Align::centre, Align::start,
            fitting_font(cr, bar.label, slot * 0.95));
}

constexpr double kPanelGap = 40.0;

Rgb row_colour(const IntervalRow& row, std::size_t index) {
  return series_colour(row.colour >= 0 ? static_cast<std::size_t>(row.colour) : index);
}

AxisTicks interval_axis(const IntervalPanel& panel) {
  if (panel.axis_lo && panel.axis_hi) return nice_axis(*panel.axis_lo, *panel.axis_hi, 4);
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const auto& r : panel.rows) {
    lo = std::min({lo, r.lower, r.point});
    hi = std::max({hi, r.upper, r.point});
  }
  if (!(lo <= hi)) return nice_axis(0.0, 1.0, 3);
  const double pad = (hi - lo) * 0.08;  // no mark on the panel's edge
  return nice_axis(lo - pad, hi + pad, 3);
}

void draw_interval_row(cairo_t* cr, const Frame& frame, const AxisTicks& x, const IntervalRow& row,
                       std::size_t index, std::size_t count) {
  const double slot = (frame.bottom - frame.top) / count;
  const double centre = frame.top + slot * (index + 0.5);
  const double point = to_pixel(x, row.point, frame.left, frame.right);
  const Rgb colour = row_colour(row, index);
  if (row.has_interval) {
    const double lo = to_pixel(x, row.lower, frame.left, frame.right);
    const double hi = to_pixel(x, row.upper, frame.left, frame.right);
    const double half = std::min(14.0, slot * 0.3);
    cairo_rectangle(cr, lo, centre - half, std::max(hi - lo, 1.5), 2 * half);
    set_colour(cr, colour, 0.75);
    cairo_fill(cr);
    set_colour(cr, kInk);
    cairo_set_line_width(cr, 2.0);
    cairo_move_to(cr, point, centre - half - 2.0);
    cairo_line_to(cr, point, centre + half + 2.0);
    cairo_stroke(cr);
  } else {
    cairo_new_sub_path(cr);
    cairo_arc(cr, point, centre, 5.0, 0.0, 2 * M_PI);
    set_colour(cr, colour);
    cairo_fill_preserve(cr);
    set_colour(cr, kInk);
    cairo_set_line_width(cr, 1.0);
    cairo_stroke(cr);
  }
}

void draw_interval_panel(cairo_t* cr, const Frame& frame, const IntervalPanel& panel) {
  const AxisTicks x = interval_axis(panel);
  cairo_set_line_width(cr, 1.0);
  for (double v : x.values) {
    const double px = to_pixel(x, v, frame.left, frame.right);
    set_colour(cr, {0.88, 0.88, 0.88});
    cairo_move_to(cr, px, frame.top);
    cairo_line_to(cr, px, frame.bottom);
    cairo_stroke(cr);
  }
  draw_x_axis(cr, frame, x);
  for (std::size_t i = 0; i < panel.rows.size(); ++i) draw_interval_row(cr, frame, x, panel.rows[i], i, panel.rows.size());
  set_colour(cr, kInk);
  draw_text(cr, panel.title, (frame.left + frame.right) / 2, frame.top - 12.0, Align::centre, Align::end,
            kTickFont + 2.0, true);
}

}  // namespace

void write_plot(const IntervalChart& chart, const std::filesystem::path& path, PlotSize size) {
  if (chart.panels.empty()) throw std::invalid_argument("an interval chart needs a panel");
  Canvas canvas(path, size);
  cairo_t* cr = canvas.cr();
  const auto& rows = chart.panels.front().rows;
  double labels = 0.0;
  for (const auto& r : rows) labels = std::max(labels, text_width(cr, r.label, kTickFont));
  const double left = 12.0 + labels + 10.0, right = size.width - 16.0;
  const double top = 40.0, bottom = size.height - (chart.note.empty() ? 50.0 : 68.0);
  const double width = (right - left - kPanelGap * (chart.panels.size() - 1)) / chart.panels.size();
  for (std::size_t p = 0; p < chart.panels.size(); ++p) {
    const double panel_left = left + p * (width + kPanelGap);
    draw_interval_panel(cr, {panel_left, top, panel_left + width, bottom}, chart.panels[p]);
  }
  set_colour(cr, kInk);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const double slot = (bottom - top) / rows.size();
    draw_text(cr, rows[i].label, left - 10.0, top + slot * (i + 0.5), Align::end, Align::centre, kTickFont);
  }
  draw_text(cr, chart.x_label, (left + right) / 2, bottom + 34.0, Align::centre, Align::start, kTickFont + 2.0);
  if (!chart.note.empty()) {
    set_colour(cr, {0.35, 0.35, 0.35});
    draw_text(cr, chart.note, 12.0, size.height - 8.0, Align::start, Align::end, kTickFont);
  }
  canvas.finish();
}

void write_plot(const BarChart& chart, const std::filesystem::path& path, PlotSize size) {
  Canvas canvas(path, size);
  const Frame frame = canvas.plot_frame();
  const AxisTicks y = value_axis(chart.bars);
  draw_y_axis(canvas.cr(), frame, y);
  for (std::size_t i = 0; i < chart.bars.size(); ++i) {
    draw_bar(canvas.cr(), frame, y, chart.bars[i], i, chart.bars.size());
  }
  draw_labels(canvas, frame, chart.title, "", chart.y_label);
  canvas.finish();
}

}  // namespace hrssm::report

#endif  // HRSSM_NO_MEDIA (canvas.cpp then defines write_plot)
