// Plots: PNG files with a valid signature and the requested IHDR size, SVG documents of the
// requested size with drawn content, the axis ticks and the palette.
#include "report/plot.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>
#include <unistd.h>

#include "common/error.h"
#include "support/media.h"
#include "support/scratch_files.h"

namespace hrssm::report {
namespace {

namespace fs = std::filesystem;
using test_support::read_all;

class ReportPlot : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("hrssm_report_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path file(const std::string& name) const { return dir_ / name; }

 private:
  fs::path dir_;
};

uint32_t big_endian_u32(const std::string& bytes, std::size_t at) {
  uint32_t v = 0;
  for (std::size_t i = 0; i < 4; ++i) v = (v << 8) | static_cast<unsigned char>(bytes[at + i]);
  return v;
}

std::size_t count_of(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

void expect_png_of_size(const fs::path& path, int width, int height) {
  const std::string bytes = read_all(path);
  ASSERT_GT(bytes.size(), 33u);
  EXPECT_EQ(bytes.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  EXPECT_EQ(big_endian_u32(bytes, 8), 13u);  // IHDR length
  EXPECT_EQ(bytes.substr(12, 4), "IHDR");
  EXPECT_EQ(big_endian_u32(bytes, 16), static_cast<uint32_t>(width));
  EXPECT_EQ(big_endian_u32(bytes, 20), static_cast<uint32_t>(height));
}

// The SVG text, after checking its prolog, its size and that it has one balanced root.
std::string expect_svg_of_size(const fs::path& path, int width, int height) {
  const std::string svg = read_all(path);
  EXPECT_EQ(svg.rfind("<?xml", 0), 0u);
  const auto root = svg.find("<svg");
  EXPECT_NE(root, std::string::npos);
  const std::string tag = svg.substr(root, svg.find('>', root) - root);
  EXPECT_NE(tag.find("width=\"" + std::to_string(width) + "px\""), std::string::npos) << tag;
  EXPECT_NE(tag.find("height=\"" + std::to_string(height) + "px\""), std::string::npos) << tag;
  EXPECT_EQ(count_of(svg, "<svg"), 1u);
  EXPECT_EQ(count_of(svg, "</svg>"), 1u);
  EXPECT_GT(svg.find("</svg>"), root);
  return svg;
}

LinePlot line_plot(const std::string& title) {
  LinePlot plot;
  plot.title = title;
  plot.x_label = "env frames";
  plot.y_label = "return";
  return plot;
}

LineSeries series(const std::string& label, std::vector<double> x, std::vector<double> y,
                  std::vector<double> lower = {}, std::vector<double> upper = {}) {
  LineSeries s;
  s.label = label;
  s.x = std::move(x);
  s.y = std::move(y);
  s.lower = std::move(lower);
  s.upper = std::move(upper);
  return s;
}

LinePlot two_curves() {
  LinePlot plot = line_plot("walker_walk");
  plot.series.push_back(series("dreamer", {0, 2e5, 5e5}, {10, 400, 700}, {5, 350, 650}, {15, 450, 750}));
  plot.series.push_back(series("hrssm", {0, 3e5, 5e5}, {20, 500, 800}));
  return plot;
}

TEST_F(ReportPlot, LinePlotPngHasTheRequestedSize) {
  HRSSM_SKIP_WITHOUT_MEDIA();
  write_plot(two_curves(), file("curve.png"), {640, 360});
  expect_png_of_size(file("curve.png"), 640, 360);
}

TEST_F(ReportPlot, LinePlotSvgHasTheRequestedSizeAndDrawnLines) {
  HRSSM_SKIP_WITHOUT_MEDIA();
  write_plot(two_curves(), file("curve.svg"), {640, 360});
  const std::string svg = expect_svg_of_size(file("curve.svg"), 640, 360);
  write_plot(line_plot("empty"), file("empty.svg"), {640, 360});
  const std::string empty = expect_svg_of_size(file("empty.svg"), 640, 360);
  EXPECT_GT(count_of(svg, "<path"), 0u);
  // Two bands, two lines and two legend swatches more than the axes alone.
  EXPECT_GE(count_of(svg, "<path"), count_of(empty, "<path") + 4);
}

TEST_F(ReportPlot, ExtensionIsCaseInsensitive) {
  HRSSM_SKIP_WITHOUT_MEDIA();
  write_plot(two_curves(), file("curve.PNG"), {300, 200});
  expect_png_of_size(file("curve.PNG"), 300, 200);
}

TEST_F(ReportPlot, BarChartPngAndSvgHaveTheRequestedSize) {
  HRSSM_SKIP_WITHOUT_MEDIA();
  const BarChart chart{"seconds per gradient step", "s",
                       {{"dreamer", 0.21, 0.02}, {"hrssm", 0.34, 0.0}}};
  write_plot(chart, file("bars.png"), {500, 400});
  expect_png_of_size(file("bars.png"), 500, 400);
  write_plot(chart, file("bars.svg"), {500, 400});
  const std::string svg = expect_svg_of_size(file("bars.svg"), 500, 400);
  EXPECT_GT(count_of(svg, "<path"), 0u);
}

TEST_F(ReportPlot, MarkersAndTheLegendNoteAreDrawn) {
  HRSSM_SKIP_WITHOUT_MEDIA();
  LinePlot plain = two_curves();
  write_plot(plain, file("plain.svg"), {640, 360});
  LinePlot marked = two_curves();
  marked.series[1].marker_x = marked.series[1].x;
  marked.series[1].marker_y = marked.series[1].y;
  marked.legend_note = "band: 95% CI";
  marked.legend = Corner::bottom_right;
  write_plot(marked, file("marked.svg"), {640, 360});
  // Three dots in one filled path, and the note's glyphs.
  EXPECT_GT(read_all(file("marked.svg")).size(), read_all(file("plain.svg")).size());
  marked.series[1].marker_y.pop_back();
  EXPECT_THROW(write_plot(marked, file("bad.svg")), std::invalid_argument);
}

TEST_F(ReportPlot, AGridIsColumnsTimesRowsOfPanels) {
  HRSSM_SKIP_WITHOUT_MEDIA();
  PlotGrid grid;
  for (int i = 0; i < 4; ++i) grid.panels.push_back(two_curves());
  grid.columns = 3;
  write_plot(grid, file("grid.png"), {300, 200});
  expect_png_of_size(file("grid.png"), 900, 400);  // 3 columns, 2 rows
  grid.panels.resize(2);
  write_plot(grid, file("two.svg"), {300, 200});
  expect_svg_of_size(file("two.svg"), 600, 200);  // fewer panels than columns: one row of 2
  EXPECT_THROW(write_plot(PlotGrid{}, file("none.png")), std::invalid_argument);
}

TEST_F(ReportPlot, IntervalChartHasTheRequestedSizeAndABarPerInterval) {
  HRSSM_SKIP_WITHOUT_MEDIA();
  IntervalChart chart;
  chart.x_label = "normalised score";
  chart.note = "bars: 95% CIs";
  for (const char* name : {"IQM", "Mean"}) {
    IntervalPanel panel;
    panel.title = name;
    panel.rows.push_back({"dreamer", 0.4, 0.3, 0.5, true, 0});
    panel.rows.push_back({"hrssm", 0.6, 0.6, 0.6, false, 1});
    chart.panels.push_back(panel);
  }
  write_plot(chart, file("aggregates.png"), {700, 200});
  expect_png_of_size(file("aggregates.png"), 700, 200);
  write_plot(chart, file("aggregates.svg"), {700, 200});
  const std::string with_bars = expect_svg_of_size(file("aggregates.svg"), 700, 200);
  for (auto& p : chart.panels) p.rows[0].has_interval = false;
  write_plot(chart, file("dots.svg"), {700, 200});
  // A bar is a filled rectangle plus its point's tick; a dot is a filled and stroked circle.
  EXPECT_NE(with_bars, read_all(file("dots.svg")));
  EXPECT_THROW(write_plot(IntervalChart{}, file("none.png")), std::invalid_argument);
}

TEST_F(ReportPlot, BadRequestsAreRejected) {
  HRSSM_SKIP_WITHOUT_MEDIA();
  EXPECT_THROW(write_plot(two_curves(), file("curve.jpg")), UsageError);
  EXPECT_THROW(write_plot(two_curves(), file("curve.png"), {50, 50}), UsageError);
  LinePlot bad = two_curves();
  bad.series[0].y.pop_back();
  EXPECT_THROW(write_plot(bad, file("bad.png")), std::invalid_argument);
  EXPECT_THROW(write_plot(two_curves(), file("no_such_dir") / "curve.png"), std::runtime_error);
  EXPECT_FALSE(fs::exists(file("curve.jpg")));
}

TEST(ReportAxis, FramesAxisInMillions) {
  const AxisTicks axis = nice_axis(0.0, 1e6);
  EXPECT_DOUBLE_EQ(axis.lo, 0.0);
  EXPECT_DOUBLE_EQ(axis.hi, 1e6);
  EXPECT_DOUBLE_EQ(axis.step, 2e5);
  EXPECT_EQ(axis.labels, (std::vector<std::string>{"0", "0.2M", "0.4M", "0.6M", "0.8M", "1M"}));
}

TEST(ReportAxis, ThousandsAndFractions) {
  EXPECT_EQ(nice_axis(0.0, 5e5).labels,
            (std::vector<std::string>{"0", "100k", "200k", "300k", "400k", "500k"}));
  const AxisTicks unit = nice_axis(0.03, 0.97);
  EXPECT_DOUBLE_EQ(unit.lo, 0.0);
  EXPECT_DOUBLE_EQ(unit.hi, 1.0);
  EXPECT_EQ(unit.labels, (std::vector<std::string>{"0", "0.2", "0.4", "0.6", "0.8", "1"}));
  EXPECT_EQ(nice_axis(-30.0, 90.0).labels,
            (std::vector<std::string>{"-40", "-20", "0", "20", "40", "60", "80", "100"}));
}

TEST(ReportAxis, AFlatRangeIsWidened) {
  const AxisTicks axis = nice_axis(5.0, 5.0);
  EXPECT_LT(axis.lo, 5.0);
  EXPECT_GT(axis.hi, 5.0);
  EXPECT_GE(axis.values.size(), 2u);
}

TEST(ReportPalette, DistinctColoursThatRepeat) {
  ASSERT_EQ(palette_size(), 8u);
  for (std::size_t i = 0; i < palette_size(); ++i) {
    for (std::size_t j = 0; j < i; ++j) {
      const Rgb a = series_colour(i), b = series_colour(j);
      EXPECT_FALSE(a.r == b.r && a.g == b.g && a.b == b.b) << i << " " << j;
    }
  }
  EXPECT_EQ(series_colour(palette_size()).b, series_colour(0).b);
}

}  // namespace
}  // namespace hrssm::report
