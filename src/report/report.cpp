#include "report/report.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <set>

#include "common/error.h"
#include "report/report_parts.h"
#include "report/text_table.h"

namespace hrssm::report {
namespace fs = std::filesystem;

namespace {

std::vector<std::string> all_tasks(const std::vector<RunData>& runs) {
  std::set<std::string> tasks;
  for (const auto& r : runs) tasks.insert(r.task);
  return {tasks.begin(), tasks.end()};
}

// Seconds per gradient step and env frames per second, one value per run that logged them.
Table wallclock_table(const std::vector<Group>& groups) {
  Table t;
  t.row_header = "Agent";
  t.columns = {"seconds per gradient step", "env frames per second"};
  for (const auto& g : groups) {
    t.rows.push_back(g.name);
    std::vector<double> step, fps;
    for (const RunData* r : g.runs) {
      if (const double s = r->mean_of("train_step_seconds"); std::isfinite(s)) step.push_back(s);
      if (const double f = r->mean_of("fps"); std::isfinite(f)) fps.push_back(f);
    }
    t.cells.push_back({step, fps});
  }
  return t;
}

// The budget summary.json's top level shows: the largest (each run's last eval counts as the
// largest of all).
std::size_t principal_budget(const std::vector<BudgetScores>& budgets) {
  std::size_t best = 0;
  for (std::size_t i = 1; i < budgets.size(); ++i) {
    const auto& a = budgets[i].at;
    const auto& b = budgets[best].at;
    if (b && (!a || *a > *b)) best = i;
  }
  return best;
}

void append(Written& to, const Written& more) { to.insert(to.end(), more.begin(), more.end()); }

// The whole of `text` as a finite number; UsageError naming `what` otherwise.
double parse_number(const std::string& text, const std::string& what) {
  std::size_t used = 0;
  double v = 0.0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (text.empty() || used != text.size() || !std::isfinite(v))
    throw UsageError(what + ": '" + text + "' is not a number");
  return v;
}

}  // namespace

std::vector<std::optional<double>> parse_budgets(const std::string& text) {
  std::vector<std::optional<double>> budgets;
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t comma = std::min(text.find(',', start), text.size());
    const std::string item = text.substr(start, comma - start);
    std::optional<double> at;
    if (item != "last") {
      const double v = parse_number(item, "--at");
      if (v < 0) throw UsageError("--at: a frame budget must be >= 0 (" + item + ")");
      if (v > 0) at = v;
    }
    if (std::find(budgets.begin(), budgets.end(), at) != budgets.end())
      throw UsageError("--at: the budget " + item + " is listed twice");
    budgets.push_back(at);
    start = comma + 1;
  }
  return budgets;
}

std::pair<std::string, ScoreRange> parse_score_range(const std::string& text) {
  const auto eq = text.find('='), colon = text.rfind(':');
  if (eq == std::string::npos || eq == 0 || colon == std::string::npos || colon < eq)
    throw UsageError("--score-range: '" + text + "' is not TASK=LOW:HIGH");
  const ScoreRange r{parse_number(text.substr(eq + 1, colon - eq - 1), "--score-range LOW"),
                     parse_number(text.substr(colon + 1), "--score-range HIGH")};
  if (!(r.high > r.low)) throw UsageError("--score-range: HIGH must be above LOW in '" + text + "'");
  return {text.substr(0, eq), r};
}

ReportResult write_report(const std::vector<RunData>& runs, const ReportOptions& o, const fs::path& out) {
  ReportData d;
  d.runs = &runs;
  d.options = o;
  if (d.options.budgets.empty()) d.options.budgets = {std::nullopt};
  d.groups = make_groups(runs);
  d.tasks = all_tasks(runs);
  const std::string baseline = resolve_baseline(d.groups, o.baseline);
  for (const auto& at : d.options.budgets) {
    d.budgets.push_back(score_budget(d.groups, at, o.normalisation, baseline, o.bootstrap));
    if (d.budgets.back().scored == 0)
      throw UsageError(at ? "no run can be scored at " + count_text(*at) +
                                " frames (a run needs an eval at or below the budget and a last eval at or after it)"
                          : "no run has an eval yet");
  }
  d.principal = principal_budget(d.budgets);
  d.wallclock = wallclock_table(d.groups);
  fs::create_directories(out);

  Written w = write_data_files(d, out);
  std::string generalization_html;
  append(w, write_generalization(d, out, generalization_html));
  append(w, write_learning_curves(d, "eval_return", "curves_", out));
  append(w, write_sample_efficiency(d, out));
  for (const auto& b : d.budgets) append(w, write_budget_figures(d, b, out));
  append(w, write_wallclock_figure(d, out));
  for (const auto& m : o.metrics) append(w, write_learning_curves(d, m, "metric_" + file_stem(m) + "_", out));
  write_text(out / "index.html", index_html(d, w, generalization_html, out));
  w.push_back("index.html");

  ReportResult result;
  result.groups = static_cast<int>(d.groups.size());
  result.runs = d.budgets[d.principal].scored;
  result.skipped = static_cast<int>(d.budgets[d.principal].skipped.size());
  result.files = w;
  return result;
}

}  // namespace hrssm::report
