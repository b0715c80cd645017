// The runs of a report grouped and scored at each frame budget: per group and task the runs'
// scores, the rliable aggregates with their intervals, the probability of improvement over the
// baseline, performance profiles and the sample-efficiency curve (IQM against frames).
//
// A run's score at a budget is its last eval return at or below it (no budget: its last eval),
// normalised by the task's score range. A run without an eval at or below the budget, or whose
// last eval comes before it (it has not trained that far), is skipped at that budget.
#pragma once

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "report/run_data.h"
#include "report/stats.h"

namespace hrssm::report {

// The runs of one label under one training distraction: what the report compares.
struct Group {
  std::string label, distraction;
  std::string name;  // "label", or "label (distraction)" when the runs have several distractions
  std::vector<const RunData*> runs;
  int colour = 0;    // its palette index in every figure
};

// Groups in the order of `runs` (load_runs sorts them).
std::vector<Group> make_groups(const std::vector<RunData>& runs);

struct RunScore {
  const RunData* run = nullptr;
  double frames = 0.0;  // of the eval scored
  double gradient_steps = 0.0;  // logged on that eval's row (NaN when not logged)
  double raw = 0.0;     // its return
  double score = 0.0;   // normalised
};

struct Skipped {
  std::filesystem::path dir;
  std::string reason;
};

struct GroupScores {
  std::map<std::string, std::vector<RunScore>> per_task;  // tasks the group has scores on
  std::vector<NamedEstimate> estimates;                   // empty without scores
  int scored = 0;

  ScoreMatrix normalised() const;  // per task (in name order) the runs' scores
  std::vector<double> raw(const std::string& task) const;
};

// P(X > Y) of a group over the baseline group of its distraction, on the tasks both have.
struct Improvement {
  std::string x, y;
  std::vector<std::string> tasks;
  Estimate estimate;
  int x_runs = 0, y_runs = 0;  // the fewest runs on a task of each
  // Why the number needs care: too few runs for an interval, or an interval of zero width.
  std::string caution;
};

struct BudgetScores {
  std::optional<double> at;
  std::vector<GroupScores> groups;  // parallel to the groups
  std::vector<Improvement> improvements;
  std::vector<Skipped> skipped;
  int scored = 0;
};

BudgetScores score_budget(const std::vector<Group>& groups, std::optional<double> at,
                          const ScoreNormalisation& normalisation, const std::string& baseline,
                          const BootstrapSettings& bootstrap);

// "2 vs 2 runs: too few for an interval", "zero-width interval: ...", or "".
std::string improvement_caution(const Estimate& e, int x_runs, int y_runs);

// The baseline label: `asked` (UsageError when no group has it), else "dreamerv3" when a group
// has it, else "".
std::string resolve_baseline(const std::vector<Group>& groups, const std::string& asked);

// Thresholds of a performance profile: 101 evenly spaced from min(0, lowest score) to 5% past
// the highest score of every group (so early-training profiles are not squeezed into [0, 0.1]).
std::vector<double> profile_thresholds(const std::vector<GroupScores>& groups);

// A group's performance profile with its bootstrap band (no band with fewer than
// kMinRunsForInterval runs on a task: lower = upper = point).
Bands profile_with_band(const GroupScores& scores, const std::vector<double>& thresholds,
                        const BootstrapSettings& bootstrap, bool& has_band);

// The sample-efficiency curve of one group: the IQM of its normalised scores at frames where
// every run of it has evaluated (the union of their eval frames inside the range all cover, at
// most `max_points` of them, up to `up_to` frames), each with its interval.
struct IqmCurve {
  std::vector<double> frames, gradient_steps;  // gradient_steps: mean over runs (NaN if unlogged)
  std::vector<Estimate> iqm;
};
IqmCurve sample_efficiency(const Group& group, const ScoreNormalisation& normalisation,
                           std::optional<double> up_to, const BootstrapSettings& bootstrap, int max_points = 25);

}  // namespace hrssm::report
