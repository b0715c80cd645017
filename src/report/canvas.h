// The drawing surface behind report/plot.h (internal to the report layer): a cairo context on a
// PNG image or an SVG document chosen by the path's extension, and the pieces every chart has
// (text, the plot frame, the y axis, the title and axis labels).
#pragma once

#include <cairo.h>

#include <filesystem>
#include <string>

#include "report/plot.h"

namespace hrssm::report {

// The plot area inside the canvas, in pixels from the top-left corner.
struct Frame {
  double left = 0.0, top = 0.0, right = 0.0, bottom = 0.0;
};

class Canvas {
 public:
  Canvas(const std::filesystem::path& path, PlotSize size);
  ~Canvas();
  Canvas(const Canvas&) = delete;
  Canvas& operator=(const Canvas&) = delete;

  cairo_t* cr() { return cr_; }
  PlotSize size() const { return size_; }
  // The plot area left after margins for the title, axis labels and tick labels.
  Frame plot_frame() const;
  // Writes the file; throws std::runtime_error when cairo or the file system fails.
  void finish();

 private:
  std::filesystem::path path_;
  PlotSize size_;
  bool png_ = false;
  cairo_surface_t* surface_ = nullptr;
  cairo_t* cr_ = nullptr;
};

inline constexpr double kTickFont = 11.0;
inline constexpr Rgb kInk{0.15, 0.15, 0.15};

enum class Align { start, centre, end };

// Draws `text` at (x, y) aligned horizontally and vertically as asked.
void draw_text(cairo_t* cr, const std::string& text, double x, double y, Align horizontal,
               Align vertical, double font_size, bool bold = false);
double text_width(cairo_t* cr, const std::string& text, double font_size);
void set_colour(cairo_t* cr, Rgb colour, double alpha = 1.0);

// A data value's pixel position on an axis that maps [axis.lo, axis.hi] to [from, to].
double to_pixel(const AxisTicks& axis, double value, double from, double to);

// Title above the frame, x label below it, y label rotated left of it.
void draw_labels(Canvas& canvas, const Frame& frame, const std::string& title,
                 const std::string& x_label, const std::string& y_label);
// Horizontal grid lines and tick labels of the y axis, and the frame's outline.
void draw_y_axis(cairo_t* cr, const Frame& frame, const AxisTicks& y);

}  // namespace hrssm::report
