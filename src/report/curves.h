// Learning curves of one agent on one task across runs whose evaluations fall at different
// env frames, and each run's score at a frame budget.
//
// Resampling: a run's value at frame f is the linear interpolation between its two evals
// around f (its eval value where f is an eval frame). Outside [first eval, last eval] the run
// has no value: it is not extrapolated, and the grid point averages only the runs that cover it.
#pragma once

#include <optional>
#include <vector>

#include "report/stats.h"

namespace hrssm::report {

struct EvalPoint {
  double frames = 0.0;
  double value = 0.0;
};

// One run's evaluations, in strictly increasing frames.
using EvalRun = std::vector<EvalPoint>;

// The run's interpolated value at `frames`, or none outside its evaluated range.
std::optional<double> value_at(const EvalRun& run, double frames);

// Every frame at which one of `runs` has an eval, sorted, each once.
std::vector<double> eval_frames(const std::vector<EvalRun>& runs);

// What a learning curve's band shows around the mean over runs.
enum class BandKind {
  bootstrap_ci,    // percentile interval of the resampled means (rliable)
  standard_error,  // mean -/+ one standard error (the HRSSM paper's figures)
};

// The mean over runs at each grid point that at least one run covers, with a band over those
// runs. A point covered by fewer than kMinRunsForInterval runs has no band (lower = upper =
// mean, has_band false). Grid points no run covers are left out.
struct CurveBand {
  std::vector<double> frames;
  std::vector<double> mean;
  std::vector<double> lower;
  std::vector<double> upper;
  std::vector<int> runs;  // how many runs cover each point
  std::vector<bool> has_band;
  BootstrapSettings bootstrap;
  BandKind kind = BandKind::bootstrap_ci;
};

CurveBand mean_curve(const std::vector<EvalRun>& runs, const std::vector<double>& grid,
                     const BootstrapSettings& settings, BandKind kind = BandKind::bootstrap_ci);

// The run's last eval at or below `budget` (its last eval when no budget is given); none when
// the run has no eval at or below the budget.
std::optional<EvalPoint> eval_at_budget(const EvalRun& run, std::optional<double> budget = std::nullopt);

}  // namespace hrssm::report
