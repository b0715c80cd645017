#include "report/curves.h"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "common/rng.h"

namespace hrssm::report {
namespace {

void check_run(const EvalRun& run) {
  if (run.empty()) throw std::invalid_argument("a run without evals");
  for (std::size_t i = 1; i < run.size(); ++i) {
    if (!(run[i].frames > run[i - 1].frames)) {
      throw std::invalid_argument("a run's eval frames must increase strictly (at " +
                                  std::to_string(run[i].frames) + ")");
    }
  }
}

bool frames_before(const EvalPoint& point, double frames) { return point.frames < frames; }

// Mean of the values at one grid point, with its band (none from too few runs).
Estimate mean_with_band(const std::vector<double>& values, const BootstrapSettings& settings, BandKind kind) {
  const ScoreMatrix one_task{values};
  if (static_cast<int>(values.size()) < kMinRunsForInterval)
    return point_only(mean(one_task), static_cast<int>(values.size()), settings);
  if (kind == BandKind::bootstrap_ci)
    return stratified_bootstrap_ci(one_task, [](const ScoreMatrix& s) { return mean(s); }, settings);
  const double m = mean(one_task), se = standard_error(values);
  return {m, m - se, m + se, settings, static_cast<int>(values.size()), true};
}

}  // namespace

std::optional<double> value_at(const EvalRun& run, double frames) {
  check_run(run);
  if (frames < run.front().frames || frames > run.back().frames) return std::nullopt;
  const auto after = std::lower_bound(run.begin(), run.end(), frames, frames_before);
  if (after->frames == frames) return after->value;
  const auto before = after - 1;
  const double fraction = (frames - before->frames) / (after->frames - before->frames);
  return before->value + fraction * (after->value - before->value);
}

std::vector<double> eval_frames(const std::vector<EvalRun>& runs) {
  std::vector<double> frames;
  for (const auto& run : runs) {
    check_run(run);
    for (const auto& p : run) frames.push_back(p.frames);
  }
  std::sort(frames.begin(), frames.end());
  frames.erase(std::unique(frames.begin(), frames.end()), frames.end());
  return frames;
}

CurveBand mean_curve(const std::vector<EvalRun>& runs, const std::vector<double>& grid,
                     const BootstrapSettings& settings, BandKind kind) {
  CurveBand band;
  band.bootstrap = settings;
  band.kind = kind;
  for (std::size_t i = 0; i < grid.size(); ++i) {
    std::vector<double> values;
    for (const auto& run : runs) {
      if (const auto v = value_at(run, grid[i])) values.push_back(*v);
    }
    if (values.empty()) continue;
    BootstrapSettings point_settings = settings;
    point_settings.seed = Rng(settings.seed).fork("curve point", i).next_u64();
    const Estimate estimate = mean_with_band(values, point_settings, kind);
    band.frames.push_back(grid[i]);
    band.mean.push_back(estimate.point);
    band.lower.push_back(estimate.lower);
    band.upper.push_back(estimate.upper);
    band.runs.push_back(static_cast<int>(values.size()));
    band.has_band.push_back(estimate.has_interval);
  }
  return band;
}

std::optional<EvalPoint> eval_at_budget(const EvalRun& run, std::optional<double> budget) {
  check_run(run);
  if (!budget) return run.back();
  const auto after = std::upper_bound(run.begin(), run.end(), *budget,
                                      [](double frames, const EvalPoint& point) { return frames < point.frames; });
  if (after == run.begin()) return std::nullopt;
  return *(after - 1);
}

}  // namespace hrssm::report
