// write_plot(BarChart): one bar per entry from zero, each in its series colour, with its value
// above it and its label below it.
#include "report/plot.h"

#ifndef HRSSM_NO_MEDIA  // -DHRSSM_MEDIA=OFF defines it: no cairo in this build

#include <algorithm>
#include <cmath>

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
  set_colour(cr, series_colour(index));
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

}  // namespace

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
