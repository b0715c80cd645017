#include "report/stats.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "common/rng.h"

namespace hrssm::report {
namespace {

void check_scores(const ScoreMatrix& scores) {
  if (scores.empty()) throw std::invalid_argument("score matrix has no tasks");
  for (const auto& runs : scores) {
    if (runs.empty()) throw std::invalid_argument("score matrix has a task without runs");
  }
}

double mean_of(const std::vector<double>& values) {
  return std::accumulate(values.begin(), values.end(), 0.0) / static_cast<double>(values.size());
}

std::vector<double> task_means(const ScoreMatrix& scores) {
  check_scores(scores);
  std::vector<double> means;
  means.reserve(scores.size());
  for (const auto& runs : scores) means.push_back(mean_of(runs));
  return means;
}

std::vector<double> pooled(const ScoreMatrix& scores) {
  check_scores(scores);
  std::vector<double> all;
  for (const auto& runs : scores) all.insert(all.end(), runs.begin(), runs.end());
  return all;
}

double median_of(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  return quantile_of_sorted(values, 0.5);
}

// P(x > y) + 0.5 P(x = y) over all pairs of one task's runs.
double task_probability_of_improvement(const std::vector<double>& x, const std::vector<double>& y) {
  double wins = 0.0;
  for (double a : x) {
    for (double b : y) wins += a > b ? 1.0 : (a == b ? 0.5 : 0.0);
  }
  return wins / static_cast<double>(x.size() * y.size());
}

// Uniform in [0, n) by Lemire's multiply-and-reject: exact, and without a division on almost
// every draw (the bootstrap draws millions).
uint64_t uniform_index(Rng& rng, uint64_t n) {
  unsigned __int128 m = static_cast<unsigned __int128>(rng.next_u64()) * n;
  auto low = static_cast<uint64_t>(m);
  if (low < n) {
    const uint64_t threshold = (0 - n) % n;
    while (low < threshold) {
      m = static_cast<unsigned __int128>(rng.next_u64()) * n;
      low = static_cast<uint64_t>(m);
    }
  }
  return static_cast<uint64_t>(m >> 64);
}

// One stratified resample: each task's runs drawn with replacement from that task.
void resample_within_tasks(const ScoreMatrix& scores, Rng& rng, ScoreMatrix& out) {
  out.resize(scores.size());
  for (std::size_t t = 0; t < scores.size(); ++t) {
    const auto& runs = scores[t];
    out[t].resize(runs.size());
    for (auto& v : out[t]) v = runs[uniform_index(rng, runs.size())];
  }
}

void check_settings(const BootstrapSettings& settings) {
  if (settings.resamples < 1) throw std::invalid_argument("bootstrap needs at least one resample");
  if (!(settings.confidence > 0.0 && settings.confidence < 1.0)) {
    throw std::invalid_argument("bootstrap confidence must lie in (0, 1)");
  }
}

// Quantile q of [first, last) as quantile_of_sorted would give it after sorting, by selection
// in place (the bootstrap takes two quantiles of 50000 values at every curve point).
double quantile_by_selection(double* first, double* last, double q) {
  const auto n = static_cast<std::size_t>(last - first);
  const double position = q * static_cast<double>(n - 1);
  const auto below = static_cast<std::size_t>(std::floor(position));
  double* nth = first + below;
  std::nth_element(first, nth, last);
  const double low = *nth;
  if (below + 1 >= n) return low;
  const double high = *std::min_element(nth + 1, last);
  return low + (position - static_cast<double>(below)) * (high - low);
}

// The percentile interval of the resampled statistics in [first, last) (reordered), around `point`.
Estimate percentile_interval(double point, double* first, double* last, const BootstrapSettings& settings) {
  const double tail = (1.0 - settings.confidence) / 2.0;
  const double lower = quantile_by_selection(first, last, tail);
  const double upper = quantile_by_selection(first, last, 1.0 - tail);
  return {point, lower, upper, settings};
}

Estimate percentile_interval(double point, std::vector<double> resampled, const BootstrapSettings& settings) {
  return percentile_interval(point, resampled.data(), resampled.data() + resampled.size(), settings);
}

}  // namespace

double ScoreNormalisation::normalise(const std::string& task, double raw) const {
  const auto it = per_task.find(task);
  const ScoreRange& range = it == per_task.end() ? default_range : it->second;
  if (range.high == range.low) throw std::invalid_argument("score range of " + task + " is empty");
  return (raw - range.low) / (range.high - range.low);
}

double quantile_of_sorted(const std::vector<double>& sorted, double q) {
  if (sorted.empty()) throw std::invalid_argument("quantile of no values");
  const double position = q * static_cast<double>(sorted.size() - 1);
  const auto below = static_cast<std::size_t>(std::floor(position));
  const std::size_t above = std::min(below + 1, sorted.size() - 1);
  const double fraction = position - static_cast<double>(below);
  return sorted[below] + fraction * (sorted[above] - sorted[below]);
}

double trimmed_mean(std::vector<double> values, double proportion) {
  if (values.empty()) throw std::invalid_argument("trimmed mean of no values");
  if (!(proportion >= 0.0 && proportion < 0.5)) {
    throw std::invalid_argument("trimmed mean proportion must lie in [0, 0.5)");
  }
  const auto cut = static_cast<std::size_t>(std::floor(proportion * values.size()));
  std::sort(values.begin(), values.end());
  const auto first = values.begin() + static_cast<std::ptrdiff_t>(cut);
  const auto last = values.end() - static_cast<std::ptrdiff_t>(cut);
  return std::accumulate(first, last, 0.0) / static_cast<double>(last - first);
}

double mean(const ScoreMatrix& scores) {
  check_scores(scores);
  double sum = 0.0;
  for (const auto& runs : scores) sum += mean_of(runs);
  return sum / static_cast<double>(scores.size());
}

double median(const ScoreMatrix& scores) { return median_of(task_means(scores)); }

int fewest_runs(const ScoreMatrix& scores) {
  check_scores(scores);
  std::size_t fewest = scores.front().size();
  for (const auto& runs : scores) fewest = std::min(fewest, runs.size());
  return static_cast<int>(fewest);
}

std::vector<double> performance_profile(const ScoreMatrix& scores, const std::vector<double>& thresholds) {
  std::vector<double> all = pooled(scores);
  std::sort(all.begin(), all.end());
  std::vector<double> fractions;
  fractions.reserve(thresholds.size());
  for (double tau : thresholds) {
    const auto above = all.end() - std::upper_bound(all.begin(), all.end(), tau);
    fractions.push_back(static_cast<double>(above) / static_cast<double>(all.size()));
  }
  return fractions;
}

double standard_error(const std::vector<double>& values) {
  if (values.empty()) throw std::invalid_argument("standard error of no values");
  if (values.size() == 1) return 0.0;
  const double n = static_cast<double>(values.size());
  const double m = mean_of(values);
  double squares = 0.0;
  for (double v : values) squares += (v - m) * (v - m);
  return std::sqrt(squares / (n - 1.0) / n);
}

Estimate point_only(double point, int fewest, const BootstrapSettings& settings) {
  return {point, point, point, settings, fewest, false};
}

double iqm(const ScoreMatrix& scores) {
  check_scores(scores);
  // The bootstrap calls this millions of times: one buffer per thread instead of one per call.
  thread_local std::vector<double> all;
  all.clear();
  for (const auto& runs : scores) all.insert(all.end(), runs.begin(), runs.end());
  const auto cut = static_cast<std::ptrdiff_t>(std::floor(0.25 * static_cast<double>(all.size())));
  std::sort(all.begin(), all.end());
  return std::accumulate(all.begin() + cut, all.end() - cut, 0.0) / static_cast<double>(all.size() - 2 * cut);
}

double optimality_gap(const ScoreMatrix& scores, double gamma) {
  double gap = 0.0;
  const auto all = pooled(scores);
  for (double x : all) gap += std::max(gamma - x, 0.0);
  return gap / static_cast<double>(all.size());
}

double probability_of_improvement(const ScoreMatrix& x, const ScoreMatrix& y) {
  check_scores(x);
  check_scores(y);
  if (x.size() != y.size()) {
    throw std::invalid_argument("probability of improvement needs both agents on the same tasks");
  }
  double sum = 0.0;
  for (std::size_t t = 0; t < x.size(); ++t) sum += task_probability_of_improvement(x[t], y[t]);
  return sum / static_cast<double>(x.size());
}

Estimate stratified_bootstrap_ci(const ScoreMatrix& scores, const AggregateStatistic& statistic,
                                 const BootstrapSettings& settings) {
  check_scores(scores);
  check_settings(settings);
  Rng rng(settings.seed);
  ScoreMatrix resample;
  std::vector<double> resampled(static_cast<std::size_t>(settings.resamples));
  for (auto& value : resampled) {
    resample_within_tasks(scores, rng, resample);
    value = statistic(resample);
  }
  Estimate e = percentile_interval(statistic(scores), std::move(resampled), settings);
  e.fewest_runs = fewest_runs(scores);
  return e;
}

Estimate stratified_bootstrap_ci(const ScoreMatrix& x, const ScoreMatrix& y,
                                 const PairStatistic& statistic,
                                 const BootstrapSettings& settings) {
  check_scores(x);
  check_scores(y);
  check_settings(settings);
  Rng rng_x = Rng(settings.seed).fork("x");
  Rng rng_y = Rng(settings.seed).fork("y");
  ScoreMatrix resample_x, resample_y;
  std::vector<double> resampled(static_cast<std::size_t>(settings.resamples));
  for (auto& value : resampled) {
    resample_within_tasks(x, rng_x, resample_x);
    resample_within_tasks(y, rng_y, resample_y);
    value = statistic(resample_x, resample_y);
  }
  Estimate e = percentile_interval(statistic(x, y), std::move(resampled), settings);
  e.fewest_runs = std::min(fewest_runs(x), fewest_runs(y));
  return e;
}

Bands stratified_bootstrap_bands(const ScoreMatrix& scores, const VectorStatistic& statistic,
                                 const BootstrapSettings& settings) {
  check_scores(scores);
  check_settings(settings);
  Bands bands;
  bands.point = statistic(scores);
  const std::size_t points = bands.point.size();
  // resampled[p * resamples + r]: point p of resample r, so each point's values are contiguous.
  const auto resamples = static_cast<std::size_t>(settings.resamples);
  std::vector<double> resampled(points * resamples);
  Rng rng(settings.seed);
  ScoreMatrix resample;
  for (std::size_t r = 0; r < resamples; ++r) {
    resample_within_tasks(scores, rng, resample);
    const std::vector<double> values = statistic(resample);
    if (values.size() != points) throw std::invalid_argument("a vector statistic changed its length");
    for (std::size_t p = 0; p < points; ++p) resampled[p * resamples + r] = values[p];
  }
  for (std::size_t p = 0; p < points; ++p) {
    double* first = resampled.data() + p * resamples;
    const Estimate e = percentile_interval(bands.point[p], first, first + resamples, settings);
    bands.lower.push_back(e.lower);
    bands.upper.push_back(e.upper);
  }
  return bands;
}

Estimate interval_if_enough_runs(const ScoreMatrix& scores, const AggregateStatistic& statistic,
                                 const BootstrapSettings& settings) {
  const int fewest = fewest_runs(scores);
  if (fewest < kMinRunsForInterval) return point_only(statistic(scores), fewest, settings);
  return stratified_bootstrap_ci(scores, statistic, settings);
}

Estimate interval_if_enough_runs(const ScoreMatrix& x, const ScoreMatrix& y, const PairStatistic& statistic,
                                 const BootstrapSettings& settings) {
  const int fewest = std::min(fewest_runs(x), fewest_runs(y));
  if (fewest < kMinRunsForInterval) return point_only(statistic(x, y), fewest, settings);
  return stratified_bootstrap_ci(x, y, statistic, settings);
}

std::vector<NamedAggregate> standard_aggregates() {
  return {{"Mean", [](const ScoreMatrix& s) { return mean(s); }},
          {"Median", [](const ScoreMatrix& s) { return median(s); }},
          {"IQM", [](const ScoreMatrix& s) { return iqm(s); }},
          {"Optimality gap", [](const ScoreMatrix& s) { return optimality_gap(s); }}};
}

std::vector<NamedEstimate> aggregate_estimates(const ScoreMatrix& scores,
                                               const BootstrapSettings& settings) {
  std::vector<NamedEstimate> out;
  for (const auto& aggregate : standard_aggregates()) {
    out.push_back({aggregate.name, interval_if_enough_runs(scores, aggregate.statistic, settings)});
  }
  return out;
}

}  // namespace hrssm::report
