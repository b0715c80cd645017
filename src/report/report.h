// `hrssm report`: everything about a set of runs in one folder (docs/experiments.md describes
// every file, option and statistic).
//
//   summary.json             per budget and group: runs, mean, median, iqm, optimality_gap of
//                            normalised scores with their `_ci`, per task {mean, std, n} of raw
//                            scores, probability of improvement over the baseline; wall-clock
//   scores.csv               every scored run at every budget (score and raw return)
//   curves_<task>.csv        every run's eval points
//   tables.md/.csv/.tex      per budget: per-task scores (mean ± std over seeds), aggregates,
//                            probability of improvement; wall-clock
//   aggregates.csv, improvement.csv, wallclock.csv   the same numbers in shortest exact form
//   curves_<task>.png/.svg   eval return against frames or gradient steps, mean and band
//   curves.png/.svg          all tasks' curves in one grid (with more than one task)
//   sample_efficiency.*      IQM against frames with its interval
//   aggregates_<b>.*, profiles_<b>.*, improvement_<b>.*   rliable's figures at budget <b>
//   wallclock.png/.svg       seconds per gradient step per group
//   metric_<m>_<task>.*      each requested metric like the curves
//   generalization.md/.csv   eval return of each training setting in each eval setting
//   index.html               all of it on one page, linking only files that exist
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "report/curves.h"
#include "report/plot.h"
#include "report/run_data.h"
#include "report/stats.h"

namespace hrssm::report {

enum class XAxis { frames, gradient_steps };

struct ReportOptions {
  // Frame budgets, each scored separately; nullopt (or none given): each run's last eval.
  std::vector<std::optional<double>> budgets;
  // The label whose runs the others are compared with (probability of improvement, within each
  // distraction setting). Empty: "dreamerv3" when there is such a label, else no comparison.
  std::string baseline;
  ScoreNormalisation normalisation;
  BootstrapSettings bootstrap;
  BandKind band = BandKind::bootstrap_ci;  // of the learning curves
  XAxis x_axis = XAxis::frames;            // of the learning and sample-efficiency curves
  std::vector<std::string> metrics;        // extra per-task curves of these logged metrics
  PlotSize plot_size;
};

struct ReportResult {
  int runs = 0;          // runs with a score at the largest budget
  int skipped = 0;       // runs without one
  int groups = 0;
  std::vector<std::string> files;  // written, relative to the output folder
};

// Writes the report of `runs` into `out` (created). UsageError when no run has a score at some
// budget or the baseline names no group.
ReportResult write_report(const std::vector<RunData>& runs, const ReportOptions& options,
                          const std::filesystem::path& out);

// The budget's name in file names and headings: "at8000", or "last" (each run's last eval).
std::string budget_tag(std::optional<double> at);

// "1e5,2.5e5,5e5" as budgets in frames ("last" or 0: each run's last eval). UsageError for text
// that is not a list of numbers >= 0, or a budget listed twice.
std::vector<std::optional<double>> parse_budgets(const std::string& text);
// "TASK=LOW:HIGH" (e.g. "cartpole_swingup=0:900"); UsageError unless LOW < HIGH.
std::pair<std::string, ScoreRange> parse_score_range(const std::string& text);

}  // namespace hrssm::report
