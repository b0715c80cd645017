// `hrssm report`: everything about a set of runs in one folder.
//
//   summary.json        per group (label and training distraction): runs, mean, median, iqm,
//                       optimality_gap of normalised scores, each with its `_ci`, per task
//                       {group: {mean, std, n}} of raw scores, probability of improvement over
//                       the baseline, seconds per gradient step and env frames per second
//   curves_<task>.png   eval return vs env frames, mean over seeds with a bootstrap band (up to
//                       the frame budget when there is one)
//   curves_<task>.svg
//   metric_<m>_<task>.* the same for each requested metric (train_return, model_loss, ...)
//   tables.md/.csv/.tex per-task final scores (mean ± std over seeds), aggregates, wall-clock
//   aggregates.csv      the aggregates with their intervals
//   wallclock.csv       seconds per gradient step and env fps per group
//   wallclock.png/.svg  seconds per gradient step per group
//   index.html          all of it on one page, with links to the runs' eval videos
//
// A run's score is its last eval return at or below the frame budget (default: its last eval),
// normalised by the score range (DMC: raw / 1000). Runs without such an eval, or whose last eval
// comes before the budget (they have not trained that far yet), are left out of the scores and
// listed under "skipped".
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "report/plot.h"
#include "report/run_data.h"
#include "report/stats.h"

namespace hrssm::report {

struct ReportOptions {
  std::optional<double> at;          // frame budget
  // The label whose runs the others are compared with (probability of improvement, within each
  // distraction setting). Empty: "dreamerv3" when there is such a label, else no comparison.
  std::string baseline;
  ScoreNormalisation normalisation;
  BootstrapSettings bootstrap;
  int curve_points = 100;
  std::vector<std::string> metrics;  // extra per-task curves of these logged metrics
  PlotSize plot_size;
};

struct ReportResult {
  int runs = 0;          // runs with a score
  int skipped = 0;       // runs without an eval at or below the budget
  int groups = 0;
  std::vector<std::string> files;  // written, relative to the output folder
};

// Writes the report of `runs` into `out` (created). UsageError when no run has a score or the
// baseline names no group.
ReportResult write_report(const std::vector<RunData>& runs, const ReportOptions& options,
                          const std::filesystem::path& out);

}  // namespace hrssm::report
