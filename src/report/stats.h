// Aggregate statistics of normalised scores across runs and tasks, after rliable
// (Agarwal et al. 2021, "Deep RL at the Edge of the Statistical Precipice").
//
// A ScoreMatrix holds one agent's scores: one entry per task, each a vector of run (seed)
// scores. Tasks are matched by index between agents. Tasks may have different numbers of runs.
//
// The aggregates follow rliable's definitions exactly:
//   mean               mean over tasks of the per-task mean over runs
//   median             median over tasks of the per-task mean over runs
//   iqm                interquartile mean of all run x task scores pooled: scipy's
//                      trim_mean(x, 0.25), which drops floor(0.25 n) scores at each end and
//                      averages the rest with equal weight (no fractional trimming: for n = 10
//                      it keeps the 3rd to 8th smallest scores, 6 of 10)
//   optimality_gap     mean of max(gamma - x, 0) over all run x task scores pooled
//   probability_of_improvement(X, Y)
//                      mean over tasks of P(x > y) + 0.5 P(x = y), over all pairs of a run
//                      of X and a run of Y on that task (the Mann-Whitney U statistic / (m n))
//   performance_profile(tau)
//                      fraction of all run x task scores pooled that are above tau (rliable's
//                      run-score distribution)
// Confidence intervals: stratified bootstrap, i.e. every resample draws each task's runs with
// replacement from that task's own runs (as many as it has), then the percentile interval of
// the statistic over the resamples (numpy's linear quantile interpolation).
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

namespace hrssm::report {

// scores[task][run]
using ScoreMatrix = std::vector<std::vector<double>>;

using AggregateStatistic = std::function<double(const ScoreMatrix&)>;
using PairStatistic = std::function<double(const ScoreMatrix&, const ScoreMatrix&)>;

// Normalised score = (raw - low) / (high - low). DMC returns lie in [0, 1000].
struct ScoreRange {
  double low = 0.0;
  double high = 1000.0;
};

// The range of every task, with optional per-task overrides.
struct ScoreNormalisation {
  ScoreRange default_range;
  std::map<std::string, ScoreRange> per_task;

  double normalise(const std::string& task, double raw) const;
};

double mean(const ScoreMatrix& scores);
double median(const ScoreMatrix& scores);
double iqm(const ScoreMatrix& scores);
double optimality_gap(const ScoreMatrix& scores, double gamma = 1.0);
double probability_of_improvement(const ScoreMatrix& x, const ScoreMatrix& y);

// Mean of `values` without the floor(proportion * n) smallest and largest (scipy trim_mean).
double trimmed_mean(std::vector<double> values, double proportion);
// Quantile q in [0, 1] of sorted values, linear interpolation between order statistics.
double quantile_of_sorted(const std::vector<double>& sorted, double q);

// Fewer runs than this on a task give no interval: a bootstrap of 2 runs has only 3 distinct
// resampled means, and its "interval" says more about the resampling than about the agent.
inline constexpr int kMinRunsForInterval = 3;
// The fewest runs any task of `scores` has.
int fewest_runs(const ScoreMatrix& scores);

// Fraction of pooled scores above each threshold.
std::vector<double> performance_profile(const ScoreMatrix& scores, const std::vector<double>& thresholds);

// Standard error of the mean of `values`: sample std / sqrt(n); 0 for one value.
double standard_error(const std::vector<double>& values);

struct BootstrapSettings {
  int resamples = 50000;  // rliable's default
  uint64_t seed = 0;
  double confidence = 0.95;
};

// A point estimate with its bootstrap interval and how the interval was drawn.
struct Estimate {
  double point = 0.0;
  double lower = 0.0;
  double upper = 0.0;
  BootstrapSettings bootstrap;
  int fewest_runs = 0;      // the fewest runs of a task behind it (of either agent for a pair)
  bool has_interval = true;  // false: fewer than kMinRunsForInterval runs; lower = upper = point
};

// The estimate without its bootstrap: the point, lower = upper = point, has_interval false.
Estimate point_only(double point, int fewest_runs, const BootstrapSettings& settings);

Estimate stratified_bootstrap_ci(const ScoreMatrix& scores, const AggregateStatistic& statistic,
                                 const BootstrapSettings& settings);
// For statistics of two agents (probability of improvement): each agent's runs are resampled
// within each task, independently of the other agent's.
Estimate stratified_bootstrap_ci(const ScoreMatrix& x, const ScoreMatrix& y,
                                 const PairStatistic& statistic,
                                 const BootstrapSettings& settings);

// A statistic with one value per threshold or grid point (performance profiles) and its
// pointwise percentile intervals from one stratified bootstrap.
using VectorStatistic = std::function<std::vector<double>(const ScoreMatrix&)>;
struct Bands {
  std::vector<double> point, lower, upper;
};
Bands stratified_bootstrap_bands(const ScoreMatrix& scores, const VectorStatistic& statistic,
                                 const BootstrapSettings& settings);

// As stratified_bootstrap_ci, but point_only when a task has fewer than kMinRunsForInterval runs.
Estimate interval_if_enough_runs(const ScoreMatrix& scores, const AggregateStatistic& statistic,
                                 const BootstrapSettings& settings);
Estimate interval_if_enough_runs(const ScoreMatrix& x, const ScoreMatrix& y, const PairStatistic& statistic,
                                 const BootstrapSettings& settings);

struct NamedAggregate {
  std::string name;
  AggregateStatistic statistic;
};
// Mean, Median, IQM and Optimality gap (gamma = 1), in that order.
std::vector<NamedAggregate> standard_aggregates();

struct NamedEstimate {
  std::string name;
  Estimate estimate;
};
// Every standard aggregate of one agent with its interval (none with fewer than
// kMinRunsForInterval runs on a task); all share `settings`.
std::vector<NamedEstimate> aggregate_estimates(const ScoreMatrix& scores,
                                               const BootstrapSettings& settings);

}  // namespace hrssm::report
