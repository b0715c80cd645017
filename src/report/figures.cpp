// The report's figures: learning curves per task (and their grid), the sample-efficiency curve,
// and per budget rliable's aggregate intervals, performance profiles and probability of
// improvement; the wall-clock bars.
#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "report/report_parts.h"
#include "report/text_table.h"

namespace hrssm::report {
namespace fs = std::filesystem;

namespace {

template <class Figure>
Written write_both(const Figure& figure, const fs::path& out, const std::string& stem, PlotSize size) {
  write_plot(figure, out / (stem + ".png"), size);
  write_plot(figure, out / (stem + ".svg"), size);
  return {stem + ".png", stem + ".svg"};
}

void append(Written& to, const Written& more) { to.insert(to.end(), more.begin(), more.end()); }

// The run's points of `metric` up to the largest budget, on the report's x axis. On gradient
// steps, a point takes the steps of its eval's own row (eval_return) or the logged
// gradient_steps at its frame; evals at the same step count (the random prefill) keep the last.
EvalRun points_on_axis(const RunData& r, const std::string& metric, const ReportOptions& o, double up_to) {
  const auto it = r.series.find(metric);
  if (it == r.series.end()) return {};
  EvalRun points;
  for (const auto& p : it->second) {
    if (p.frames > up_to) break;
    if (o.x_axis == XAxis::frames) {
      points.push_back(p);
      continue;
    }
    const auto steps = r.series.find(metric == "eval_return" ? "eval_gradient_steps" : "gradient_steps");
    if (steps == r.series.end()) return {};
    const std::optional<double> x = value_at(steps->second, p.frames);
    if (!x) continue;
    while (!points.empty() && points.back().frames >= *x) points.pop_back();
    points.push_back({*x, p.value});
  }
  return points;
}

double largest_budget(const ReportData& d) {
  double up_to = std::numeric_limits<double>::infinity();
  bool all = true;
  double largest = 0.0;
  for (const auto& b : d.budgets) {
    if (!b.at) all = false;
    else largest = std::max(largest, *b.at);
  }
  return all ? largest : up_to;
}

std::string runs_text(std::size_t n) { return std::to_string(n) + (n == 1 ? " run" : " runs"); }

LinePlot learning_curve(const ReportData& d, const std::string& task, const std::string& metric, bool& any_band) {
  const ReportOptions& o = d.options;
  std::string words = metric;
  std::replace(words.begin(), words.end(), '_', ' ');
  LinePlot plot;
  plot.title = task + ": " + words;
  plot.x_label = x_axis_label(o.x_axis);
  plot.y_label = words;
  plot.legend = Corner::bottom_right;  // learning curves rise away from it
  const double up_to = largest_budget(d);
  for (const auto& g : d.groups) {
    std::vector<EvalRun> runs;
    for (const RunData* r : g.runs)
      if (r->task == task)
        if (EvalRun p = points_on_axis(*r, metric, o, up_to); !p.empty()) runs.push_back(std::move(p));
    if (runs.empty()) continue;
    const CurveBand band = mean_curve(runs, eval_frames(runs), o.bootstrap, o.band);
    any_band = any_band || std::find(band.has_band.begin(), band.has_band.end(), true) != band.has_band.end();
    plot.series.push_back({g.name + " (" + runs_text(runs.size()) + ")", band.frames, band.mean, band.lower,
                           band.upper, band.frames, band.mean, g.colour});
  }
  return plot;
}

}  // namespace

std::string x_axis_label(XAxis axis) { return axis == XAxis::frames ? "env frames" : "gradient steps"; }

std::string band_note(BandKind kind, double confidence, bool any_band) {
  const std::string needs = " (at points with " + std::to_string(kMinRunsForInterval) + "+ runs)";
  if (!any_band) return "no band: fewer than " + std::to_string(kMinRunsForInterval) + " runs at every point";
  if (kind == BandKind::standard_error) return "line: mean; band: +/- 1 standard error" + needs;
  return fmt::format("line: mean; band: {:g}% stratified-bootstrap CI", confidence * 100.0) + needs;
}

Written write_learning_curves(const ReportData& d, const std::string& metric, const std::string& prefix,
                              const fs::path& out) {
  Written written;
  PlotGrid grid;
  for (const auto& task : d.tasks) {
    bool any_band = false;
    LinePlot plot = learning_curve(d, task, metric, any_band);
    if (plot.series.empty()) continue;
    plot.legend_note = band_note(d.options.band, d.options.bootstrap.confidence, any_band);
    const std::string stem = prefix + file_stem(task);
    append(written, write_both(plot, out, stem, d.options.plot_size));
    grid.panels.push_back(std::move(plot));
  }
  if (grid.panels.size() > 1) {
    grid.columns = std::min<int>(3, static_cast<int>(grid.panels.size()));
    const std::string stem = prefix == "curves_" ? "curves" : prefix + "all";
    append(written, write_both(grid, out, stem, {d.options.plot_size.width * 3 / 4, d.options.plot_size.height * 3 / 4}));
  }
  return written;
}

Written write_sample_efficiency(const ReportData& d, const fs::path& out) {
  const ReportOptions& o = d.options;
  LinePlot plot;
  plot.title = "Sample efficiency: IQM of normalised scores";
  plot.x_label = x_axis_label(o.x_axis);
  plot.y_label = "IQM normalised score";
  plot.legend = Corner::bottom_right;
  const double up_to = largest_budget(d);
  bool any_band = false;
  for (const auto& g : d.groups) {
    const IqmCurve c = sample_efficiency(g, o.normalisation, std::isfinite(up_to) ? std::optional(up_to) : std::nullopt,
                                         o.bootstrap);
    LineSeries s;
    s.label = g.name + " (" + runs_text(g.runs.size()) + ")";
    s.colour = g.colour;
    for (std::size_t i = 0; i < c.frames.size(); ++i) {
      const double x = o.x_axis == XAxis::frames ? c.frames[i] : c.gradient_steps[i];
      if (!std::isfinite(x) || (!s.x.empty() && x <= s.x.back())) continue;
      s.x.push_back(x);
      s.y.push_back(c.iqm[i].point);
      s.lower.push_back(c.iqm[i].lower);
      s.upper.push_back(c.iqm[i].upper);
      any_band = any_band || c.iqm[i].has_interval;
    }
    s.marker_x = s.x;
    s.marker_y = s.y;
    if (!s.x.empty()) plot.series.push_back(std::move(s));
  }
  if (plot.series.empty()) return {};
  plot.legend_note = any_band ? fmt::format("band: {:g}% stratified-bootstrap CI", o.bootstrap.confidence * 100.0) +
                                    " (" + std::to_string(kMinRunsForInterval) + "+ runs per task)"
                              : band_note(o.band, o.bootstrap.confidence, false);
  return write_both(plot, out, "sample_efficiency", o.plot_size);
}

Written write_budget_figures(const ReportData& d, const BudgetScores& b, const fs::path& out) {
  const ReportOptions& o = d.options;
  const std::string tag = budget_tag(b.at);
  const std::string at_words = b.at ? " at " + count_text(*b.at) + " frames" : " at each run's last eval";
  const std::string no_interval = "a dot: no interval (fewer than " + std::to_string(kMinRunsForInterval) +
                                  " runs on a task)";
  Written written;
  IntervalChart aggregates;
  aggregates.x_label = "normalised score" + at_words;
  aggregates.note = fmt::format("bars: {:g}% stratified-bootstrap CIs, {} resamples; ", o.bootstrap.confidence * 100.0,
                                o.bootstrap.resamples) + no_interval;
  for (const char* name : {"Median", "IQM", "Mean", "Optimality gap"}) {
    IntervalPanel panel{name, {}, std::nullopt, std::nullopt};
    for (std::size_t g = 0; g < d.groups.size(); ++g)
      for (const auto& e : b.groups[g].estimates)
        if (e.name == name)
          panel.rows.push_back({d.groups[g].name, e.estimate.point, e.estimate.lower, e.estimate.upper,
                                e.estimate.has_interval, d.groups[g].colour});
    if (!panel.rows.empty()) aggregates.panels.push_back(std::move(panel));
  }
  if (aggregates.panels.empty()) return written;
  const int rows = static_cast<int>(aggregates.panels.front().rows.size());
  append(written, write_both(aggregates, out, "aggregates_" + tag, {1000, 110 + 44 * rows}));

  LinePlot profiles;
  profiles.title = "Performance profiles" + at_words;
  profiles.x_label = "normalised score (tau)";
  profiles.y_label = "fraction of runs with score > tau";
  profiles.legend = Corner::top_right;
  const std::vector<double> taus = profile_thresholds(b.groups);
  bool any_band = false;
  for (std::size_t g = 0; g < d.groups.size(); ++g) {
    if (b.groups[g].scored == 0) continue;
    bool has_band = false;
    const Bands p = profile_with_band(b.groups[g], taus, o.bootstrap, has_band);
    any_band = any_band || has_band;
    profiles.series.push_back({d.groups[g].name + " (" + runs_text(b.groups[g].scored) + ")", taus, p.point, p.lower,
                               p.upper, {}, {}, d.groups[g].colour});
  }
  profiles.legend_note = any_band ? fmt::format("band: {:g}% stratified-bootstrap CI", o.bootstrap.confidence * 100.0)
                                  : "no band: fewer than " + std::to_string(kMinRunsForInterval) + " runs on a task";
  append(written, write_both(profiles, out, "profiles_" + tag, o.plot_size));

  if (!b.improvements.empty()) {
    IntervalChart poi;
    poi.x_label = "P(X > Y)" + at_words;
    poi.note = fmt::format("{:g}% stratified-bootstrap CIs; ", o.bootstrap.confidence * 100.0) + no_interval;
    IntervalPanel panel{"Probability of improvement", {}, 0.0, 1.0};
    for (const auto& imp : b.improvements) {
      const auto g = std::find_if(d.groups.begin(), d.groups.end(), [&](const Group& x) { return x.name == imp.x; });
      panel.rows.push_back({imp.x + " > " + imp.y, imp.estimate.point, imp.estimate.lower, imp.estimate.upper,
                            imp.estimate.has_interval, g == d.groups.end() ? -1 : g->colour});
    }
    poi.panels.push_back(std::move(panel));
    append(written, write_both(poi, out, "improvement_" + tag,
                               {800, 110 + 44 * static_cast<int>(b.improvements.size())}));
  }
  return written;
}

Written write_wallclock_figure(const ReportData& d, const fs::path& out) {
  BarChart bars;
  bars.title = "Seconds per gradient step (mean ± std over runs)";
  bars.y_label = "seconds";
  for (std::size_t i = 0; i < d.groups.size(); ++i)
    if (!d.wallclock.cells[i][0].empty()) {
      const MeanStd s = mean_std(d.wallclock.cells[i][0]);
      bars.bars.push_back({d.groups[i].name, s.mean, s.std_dev, d.groups[i].colour});
    }
  if (bars.bars.empty()) return {};
  return write_both(bars, out, "wallclock", d.options.plot_size);
}

}  // namespace hrssm::report
