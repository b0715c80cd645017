#include "report/scoring.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>

#include "common/error.h"
#include "common/rng.h"
#include "report/text_table.h"

namespace hrssm::report {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The gradient steps logged on the row of the eval at `frames`, NaN when not logged.
double eval_gradient_steps(const RunData& run, double frames) {
  const auto it = run.series.find("eval_gradient_steps");
  if (it == run.series.end()) return kNaN;
  for (const auto& p : it->second)
    if (p.frames == frames) return p.value;
  return kNaN;
}

// The run's score at the budget, or why it has none.
std::optional<RunScore> score_run(const RunData& r, std::optional<double> at, const ScoreNormalisation& normalisation,
                                  std::string& reason) {
  const EvalRun& evals = r.evals();
  if (evals.empty()) {
    reason = "no eval yet";
    return std::nullopt;
  }
  // A run that has not reached the budget would be scored earlier in training than the others.
  if (at && evals.back().frames < *at) {
    reason = "its last eval is at " + count_text(evals.back().frames) + " frames, before the budget";
    return std::nullopt;
  }
  const std::optional<EvalPoint> e = eval_at_budget(evals, at);
  if (!e) {
    reason = "no eval at or below " + count_text(*at) + " frames";
    return std::nullopt;
  }
  return RunScore{&r, e->frames, eval_gradient_steps(r, e->frames), e->value, normalisation.normalise(r.task, e->value)};
}

std::vector<Improvement> improvements(const std::vector<Group>& groups, const std::vector<GroupScores>& scores,
                                      const std::string& baseline, const BootstrapSettings& bootstrap) {
  const PairStatistic poi = [](const ScoreMatrix& a, const ScoreMatrix& b) { return probability_of_improvement(a, b); };
  std::vector<Improvement> out;
  for (std::size_t b = 0; b < groups.size(); ++b) {
    if (groups[b].label != baseline) continue;
    for (std::size_t g = 0; g < groups.size(); ++g) {
      if (groups[g].label == baseline || groups[g].distraction != groups[b].distraction) continue;
      Improvement imp{groups[g].name, groups[b].name, {}, {}, 0, 0, ""};
      ScoreMatrix x, y;
      for (const auto& [task, runs] : scores[g].per_task) {
        if (!scores[b].per_task.count(task)) continue;
        imp.tasks.push_back(task);
        x.push_back(scores[g].raw(task));  // P(X > Y) is invariant to the (shared, monotone) normalisation
        y.push_back(scores[b].raw(task));
      }
      if (x.empty()) continue;
      imp.x_runs = fewest_runs(x);
      imp.y_runs = fewest_runs(y);
      imp.estimate = interval_if_enough_runs(x, y, poi, bootstrap);
      imp.caution = improvement_caution(imp.estimate, imp.x_runs, imp.y_runs);
      out.push_back(std::move(imp));
    }
  }
  return out;
}

}  // namespace

std::vector<Group> make_groups(const std::vector<RunData>& runs) {
  std::set<std::string> distractions;
  for (const auto& r : runs) distractions.insert(r.distraction);
  std::vector<Group> groups;
  for (const auto& r : runs) {
    auto it = std::find_if(groups.begin(), groups.end(),
                           [&](const Group& g) { return g.label == r.label && g.distraction == r.distraction; });
    if (it == groups.end()) {
      Group g;
      g.label = r.label;
      g.distraction = r.distraction;
      g.name = distractions.size() > 1 ? r.label + " (" + r.distraction + ")" : r.label;
      g.colour = static_cast<int>(groups.size());
      groups.push_back(std::move(g));
      it = groups.end() - 1;
    }
    it->runs.push_back(&r);
  }
  return groups;
}

ScoreMatrix GroupScores::normalised() const {
  ScoreMatrix m;
  for (const auto& [task, runs] : per_task) {
    m.emplace_back();
    for (const auto& s : runs) m.back().push_back(s.score);
  }
  return m;
}

std::vector<double> GroupScores::raw(const std::string& task) const {
  std::vector<double> values;
  for (const auto& s : per_task.at(task)) values.push_back(s.raw);
  return values;
}

std::string improvement_caution(const Estimate& e, int x_runs, int y_runs) {
  const std::string runs = std::to_string(x_runs) + " vs " + std::to_string(y_runs) + " runs";
  if (!e.has_interval) return runs + ": too few for an interval (needs " + std::to_string(kMinRunsForInterval) + ")";
  if (e.lower == e.upper)
    return runs + ": every resample gives the same value (the samples do not overlap), not certainty";
  return "";
}

BudgetScores score_budget(const std::vector<Group>& groups, std::optional<double> at,
                          const ScoreNormalisation& normalisation, const std::string& baseline,
                          const BootstrapSettings& bootstrap) {
  BudgetScores b;
  b.at = at;
  for (const auto& g : groups) {
    GroupScores s;
    for (const RunData* r : g.runs) {
      std::string reason;
      if (auto score = score_run(*r, at, normalisation, reason)) {
        s.per_task[r->task].push_back(*score);
        ++s.scored;
      } else {
        b.skipped.push_back({r->dir, reason});
      }
    }
    if (s.scored > 0) s.estimates = aggregate_estimates(s.normalised(), bootstrap);
    b.scored += s.scored;
    b.groups.push_back(std::move(s));
  }
  b.improvements = improvements(groups, b.groups, baseline, bootstrap);
  return b;
}

std::string resolve_baseline(const std::vector<Group>& groups, const std::string& asked) {
  const auto has = [&](const std::string& label) {
    return std::any_of(groups.begin(), groups.end(), [&](const Group& g) { return g.label == label; });
  };
  if (!asked.empty()) {
    if (!has(asked)) {
      std::string known;
      for (const auto& g : groups) known += (known.empty() ? "" : ", ") + g.label;
      throw UsageError("--baseline " + asked + " names no agent of these runs (" + known + ")");
    }
    return asked;
  }
  return has("dreamerv3") ? "dreamerv3" : "";
}

std::vector<double> profile_thresholds(const std::vector<GroupScores>& groups) {
  double lo = 0.0, hi = -std::numeric_limits<double>::infinity();
  for (const auto& g : groups)
    for (const auto& [task, runs] : g.per_task)
      for (const auto& s : runs) {
        lo = std::min(lo, s.score);
        hi = std::max(hi, s.score);
      }
  if (!(hi > lo)) hi = lo + 1.0;
  hi += 0.05 * (hi - lo);  // every profile reaches 0 inside the plot
  std::vector<double> taus(101);
  for (int i = 0; i <= 100; ++i) taus[i] = lo + (hi - lo) * i / 100.0;
  return taus;
}

Bands profile_with_band(const GroupScores& scores, const std::vector<double>& thresholds,
                        const BootstrapSettings& bootstrap, bool& has_band) {
  const ScoreMatrix m = scores.normalised();
  has_band = fewest_runs(m) >= kMinRunsForInterval;
  if (!has_band) {
    const std::vector<double> p = performance_profile(m, thresholds);
    return {p, p, p};
  }
  return stratified_bootstrap_bands(m, [&](const ScoreMatrix& s) { return performance_profile(s, thresholds); },
                                    bootstrap);
}

IqmCurve sample_efficiency(const Group& group, const ScoreNormalisation& normalisation, std::optional<double> up_to,
                           const BootstrapSettings& bootstrap, int max_points) {
  IqmCurve curve;
  std::vector<EvalRun> runs;
  double first = -std::numeric_limits<double>::infinity(), last = std::numeric_limits<double>::infinity();
  for (const RunData* r : group.runs) {
    if (r->evals().empty()) continue;
    runs.push_back(r->evals());
    first = std::max(first, r->evals().front().frames);
    last = std::min(last, r->evals().back().frames);
  }
  if (runs.empty()) return curve;
  if (up_to) last = std::min(last, *up_to);
  std::vector<double> frames;
  for (double f : eval_frames(runs))
    if (f >= first && f <= last) frames.push_back(f);
  if (static_cast<int>(frames.size()) > max_points) {  // evenly thinned, the last kept
    std::vector<double> thinned;
    for (int i = 0; i < max_points; ++i)
      thinned.push_back(frames[static_cast<std::size_t>(std::llround(double(i) * (frames.size() - 1) / (max_points - 1)))]);
    frames = thinned;
  }
  for (std::size_t i = 0; i < frames.size(); ++i) {
    std::map<std::string, std::vector<double>> per_task;
    double steps = 0.0;
    for (const RunData* r : group.runs) {
      if (r->evals().empty()) continue;
      per_task[r->task].push_back(normalisation.normalise(r->task, *value_at(r->evals(), frames[i])));
      const auto g = r->series.find("eval_gradient_steps");
      const auto at = g == r->series.end() ? std::nullopt : value_at(g->second, frames[i]);
      steps += at ? *at : kNaN;
    }
    ScoreMatrix m;
    for (auto& [task, scores] : per_task) m.push_back(std::move(scores));
    BootstrapSettings point = bootstrap;
    point.seed = Rng(bootstrap.seed).fork("sample efficiency", i).next_u64();
    curve.frames.push_back(frames[i]);
    curve.gradient_steps.push_back(steps / static_cast<double>(runs.size()));
    curve.iqm.push_back(interval_if_enough_runs(m, [](const ScoreMatrix& s) { return iqm(s); }, point));
  }
  return curve;
}

}  // namespace hrssm::report
