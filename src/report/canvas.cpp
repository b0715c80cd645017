// The palette always; the cairo canvas only in builds with cairo (HRSSM_NO_MEDIA, from
// -DHRSSM_MEDIA=OFF, leaves it out, and bar_chart.cpp and line_plot.cpp with it: the
// write_plot at the end of this file then refuses every plot).
#include "report/plot.h"

#include <iterator>

#ifndef HRSSM_NO_MEDIA
#include "report/canvas.h"

#include <cairo-svg.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <iterator>
#include <map>
#include <stdexcept>
#include <string>
#endif  // HRSSM_NO_MEDIA

#include "common/error.h"

namespace hrssm::report {
namespace {

#ifndef HRSSM_NO_MEDIA
constexpr double kLabelFont = 13.0;
constexpr double kTitleFont = 15.0;
constexpr Rgb kGrid{0.88, 0.88, 0.88};

std::string lower_extension(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

// cairo numbers the surfaces of an SVG document with a counter of the whole process, so the
// same figure drawn twice in one process would differ: number them from 1 in document order.
void renumber_svg_surfaces(const std::filesystem::path& path) {
  std::string svg;
  {
    std::ifstream in(path, std::ios::binary);
    svg.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  const std::string word = "surface";
  std::map<std::string, std::string> renamed;
  std::string out;
  std::size_t at = 0;
  for (std::size_t hit = svg.find(word); hit != std::string::npos; hit = svg.find(word, at)) {
    std::size_t end = hit + word.size();
    while (end < svg.size() && std::isdigit(static_cast<unsigned char>(svg[end]))) ++end;
    out.append(svg, at, hit + word.size() - at);
    if (end > hit + word.size()) {
      const std::string number = svg.substr(hit + word.size(), end - hit - word.size());
      auto it = renamed.try_emplace(number, std::to_string(renamed.size() + 1)).first;
      out += it->second;
    }
    at = end;
  }
  out.append(svg, at, std::string::npos);
  std::ofstream write(path, std::ios::binary | std::ios::trunc);
  write << out;
  if (!write) throw std::runtime_error("cannot write plot " + path.string());
}

void check_status(cairo_status_t status, const std::filesystem::path& path) {
  if (status != CAIRO_STATUS_SUCCESS) {
    throw std::runtime_error("cannot write plot " + path.string() + ": " +
                             cairo_status_to_string(status));
  }
}
#endif  // HRSSM_NO_MEDIA

// Okabe and Ito's colour-blind-safe palette, the yellow (hard to see on white) last.
constexpr Rgb kPalette[] = {
    {0.000, 0.447, 0.698},  // blue
    {0.902, 0.624, 0.000},  // orange
    {0.000, 0.620, 0.451},  // bluish green
    {0.835, 0.369, 0.000},  // vermillion
    {0.800, 0.475, 0.655},  // reddish purple
    {0.337, 0.706, 0.914},  // sky blue
    {0.000, 0.000, 0.000},  // black
    {0.941, 0.894, 0.259},  // yellow
};

}  // namespace

std::size_t palette_size() { return std::size(kPalette); }

Rgb series_colour(std::size_t index) { return kPalette[index % palette_size()]; }

#ifndef HRSSM_NO_MEDIA
Canvas::Canvas(const std::filesystem::path& path, PlotSize size) : path_(path), size_(size) {
  if (size.width < 100 || size.height < 100) {
    throw UsageError("plot size must be at least 100x100 pixels");
  }
  const std::string ext = lower_extension(path);
  if (ext == ".png") {
    png_ = true;
    surface_ = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, size.width, size.height);
  } else if (ext == ".svg") {
    surface_ = cairo_svg_surface_create(path.c_str(), size.width, size.height);
    cairo_svg_surface_set_document_unit(surface_, CAIRO_SVG_UNIT_PX);
  } else {
    throw UsageError("plot file " + path.string() + " must end in .png or .svg");
  }
  cr_ = cairo_create(surface_);
  check_status(cairo_status(cr_), path_);
  cairo_set_source_rgb(cr_, 1.0, 1.0, 1.0);
  cairo_paint(cr_);
}

Canvas::~Canvas() {
  if (cr_) cairo_destroy(cr_);
  if (surface_) cairo_surface_destroy(surface_);
}

Frame frame_in(const Cell& cell) {
  return {cell.x + 72.0, cell.y + 40.0, cell.x + cell.width - 20.0, cell.y + cell.height - 55.0};
}

Frame Canvas::plot_frame() const { return frame_in(whole()); }

void Canvas::finish() {
  check_status(cairo_status(cr_), path_);
  cairo_surface_flush(surface_);
  if (png_) check_status(cairo_surface_write_to_png(surface_, path_.c_str()), path_);
  cairo_surface_finish(surface_);
  check_status(cairo_surface_status(surface_), path_);
  if (!png_) renumber_svg_surfaces(path_);
}

void set_colour(cairo_t* cr, Rgb colour, double alpha) {
  cairo_set_source_rgba(cr, colour.r, colour.g, colour.b, alpha);
}

double text_width(cairo_t* cr, const std::string& text, double font_size) {
  cairo_set_font_size(cr, font_size);
  cairo_text_extents_t extents;
  cairo_text_extents(cr, text.c_str(), &extents);
  return extents.x_advance;
}

void draw_text(cairo_t* cr, const std::string& text, double x, double y, Align horizontal,
               Align vertical, double font_size, bool bold) {
  cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL,
                         bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
  const double width = text_width(cr, text, font_size);
  cairo_font_extents_t font;
  cairo_font_extents(cr, &font);
  const double shift_x = horizontal == Align::start    ? 0.0
                         : horizontal == Align::centre ? width / 2
                                                       : width;
  // Vertical alignment on the font's ascent: start = top, centre = middle, end = baseline.
  const double shift_y = vertical == Align::start ? font.ascent
                         : vertical == Align::centre ? font.ascent / 2 : 0.0;
  cairo_move_to(cr, x - shift_x, y + shift_y);
  cairo_show_text(cr, text.c_str());
}

double to_pixel(const AxisTicks& axis, double value, double from, double to) {
  return from + (value - axis.lo) / (axis.hi - axis.lo) * (to - from);
}

void draw_labels(Canvas& canvas, const Frame& frame, const std::string& title,
                 const std::string& x_label, const std::string& y_label) {
  draw_labels(canvas.cr(), canvas.whole(), frame, title, x_label, y_label);
}

void draw_labels(cairo_t* cr, const Cell& cell, const Frame& frame, const std::string& title,
                 const std::string& x_label, const std::string& y_label) {
  set_colour(cr, kInk);
  const double middle_x = (frame.left + frame.right) / 2;
  draw_text(cr, title, middle_x, (cell.y + frame.top) / 2, Align::centre, Align::centre, kTitleFont, true);
  draw_text(cr, x_label, middle_x, cell.y + cell.height - 8.0, Align::centre, Align::end, kLabelFont);
  cairo_save(cr);
  cairo_translate(cr, cell.x + 16.0, (frame.top + frame.bottom) / 2);
  cairo_rotate(cr, -M_PI / 2);
  draw_text(cr, y_label, 0.0, 0.0, Align::centre, Align::centre, kLabelFont);
  cairo_restore(cr);
}

void draw_x_axis(cairo_t* cr, const Frame& frame, const AxisTicks& x) {
  set_colour(cr, kInk);
  cairo_set_line_width(cr, 1.0);
  for (std::size_t i = 0; i < x.values.size(); ++i) {
    const double px = to_pixel(x, x.values[i], frame.left, frame.right);
    cairo_move_to(cr, px, frame.bottom);
    cairo_line_to(cr, px, frame.bottom + 5.0);
    cairo_stroke(cr);
    draw_text(cr, x.labels[i], px, frame.bottom + 8.0, Align::centre, Align::start, kTickFont);
  }
}

void draw_y_axis(cairo_t* cr, const Frame& frame, const AxisTicks& y) {
  cairo_set_line_width(cr, 1.0);
  for (std::size_t i = 0; i < y.values.size(); ++i) {
    const double py = to_pixel(y, y.values[i], frame.bottom, frame.top);
    set_colour(cr, kGrid);
    cairo_move_to(cr, frame.left, py);
    cairo_line_to(cr, frame.right, py);
    cairo_stroke(cr);
    set_colour(cr, kInk);
    draw_text(cr, y.labels[i], frame.left - 6.0, py, Align::end, Align::centre, kTickFont);
  }
  set_colour(cr, kInk);
  cairo_rectangle(cr, frame.left, frame.top, frame.right - frame.left, frame.bottom - frame.top);
  cairo_stroke(cr);
}

#else  // HRSSM_NO_MEDIA

namespace {
[[noreturn]] void refuse_plot(const std::filesystem::path& path) {
  throw UsageError("cannot write plot " + path.string() +
                   ": this build has no plot support (built with -DHRSSM_MEDIA=OFF)");
}
}  // namespace

void write_plot(const LinePlot&, const std::filesystem::path& path, PlotSize) { refuse_plot(path); }
void write_plot(const BarChart&, const std::filesystem::path& path, PlotSize) { refuse_plot(path); }
void write_plot(const IntervalChart&, const std::filesystem::path& path, PlotSize) { refuse_plot(path); }
void write_plot(const PlotGrid&, const std::filesystem::path& path, PlotSize) { refuse_plot(path); }

#endif  // HRSSM_NO_MEDIA

}  // namespace hrssm::report
