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

// A panel's whole area (its frame plus margins) in the canvas.
struct Cell {
  double x = 0.0, y = 0.0, width = 0.0, height = 0.0;
};

// The plot area of a cell after margins for its title, axis labels and tick labels.
Frame frame_in(const Cell& cell);

class Canvas {
 public:
  Canvas(const std::filesystem::path& path, PlotSize size);
  Cell whole() const { return {0.0, 0.0, double(size_.width), double(size_.height)}; }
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

// Title above the frame, x label below it, y label rotated left of it, within `cell`.
void draw_labels(cairo_t* cr, const Cell& cell, const Frame& frame, const std::string& title,
                 const std::string& x_label, const std::string& y_label);
// The same for a frame that fills the canvas.
void draw_labels(Canvas& canvas, const Frame& frame, const std::string& title,
                 const std::string& x_label, const std::string& y_label);
// Ticks and tick labels of an x axis below the frame.
void draw_x_axis(cairo_t* cr, const Frame& frame, const AxisTicks& x);
// Horizontal grid lines and tick labels of the y axis, and the frame's outline.
void draw_y_axis(cairo_t* cr, const Frame& frame, const AxisTicks& y);

}  // namespace hrssm::report
