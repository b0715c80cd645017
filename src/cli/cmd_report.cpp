// `hrssm report`: learning curves, rliable's aggregates, profiles and probability of
// improvement with bootstrap CIs at one or more frame budgets, per-run scores, tables, a
// generalisation table and an index.html for runs and sweeps (docs/experiments.md).
#include <cstdio>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "cli/command.h"
#include "common/error.h"
#include "env/task.h"
#include "report/report.h"
#include "report/run_data.h"

namespace hrssm::cli {
namespace {

namespace fs = std::filesystem;

struct ReportCommandOptions {
  std::vector<std::string> dirs;
  std::string out;
  std::string at;  // empty: each run's last eval
  std::string baseline;
  double score_low = 0.0, score_high = 1000.0;
  std::vector<std::string> score_ranges;
  int resamples = 50000;
  uint64_t seed = 0;
  double confidence = 0.95;
  std::string band = "ci";
  std::string x_axis = "frames";
  std::vector<std::string> metrics;
};

report::ReportOptions report_options(const ReportCommandOptions& o) {
  if (!(o.score_high > o.score_low)) throw UsageError("--score-high must be above --score-low");
  if (!(o.confidence > 0.0 && o.confidence < 1.0)) throw UsageError("--confidence must lie in (0, 1)");
  report::ReportOptions ro;
  if (!o.at.empty()) ro.budgets = report::parse_budgets(o.at);
  ro.baseline = o.baseline;
  ro.normalisation.default_range = {o.score_low, o.score_high};
  for (const auto& text : o.score_ranges) {
    const auto [task, range] = report::parse_score_range(text);
    ro.normalisation.per_task[env::canonical_task_name(task)] = range;
  }
  ro.bootstrap = {o.resamples, o.seed, o.confidence};
  ro.band = o.band == "se" ? report::BandKind::standard_error : report::BandKind::bootstrap_ci;
  ro.x_axis = o.x_axis == "gradient_steps" ? report::XAxis::gradient_steps : report::XAxis::frames;
  ro.metrics = o.metrics;
  return ro;
}

int run(const ReportCommandOptions& o) {
  const report::ReportOptions ro = report_options(o);
  std::vector<fs::path> paths(o.dirs.begin(), o.dirs.end());
  const std::vector<report::RunData> runs = report::load_runs(paths, env::canonical_task_name);
  std::fprintf(stderr, "hrssm report: %zu runs, %d bootstrap resamples\n", runs.size(), o.resamples);
  const report::ReportResult result = report::write_report(runs, ro, o.out);
  nlohmann::json j = {{"out", o.out},          {"runs", result.runs}, {"skipped", result.skipped},
                      {"groups", result.groups}, {"files", result.files},
                      {"index", (fs::path(o.out) / "index.html").string()}};
  std::printf("%s\n", j.dump().c_str());
  return 0;
}

CommandRegistration reg(
    "report",
    "Curves, rliable aggregates/profiles/probability of improvement with bootstrap CIs, per-run scores, tables "
    "and index.html for runs and sweeps",
    [](CLI::App& sub) {
      auto o = std::make_shared<ReportCommandOptions>();
      sub.footer(
          "Every folder below the given ones that holds config.yaml and metrics.jsonl is a run; runs are grouped "
          "by label (the agent, or the sweep's agent + --vary values) and training distraction. Writes "
          "index.html, summary.json, scores.csv, curves_<task>.png/.svg/.csv, sample_efficiency.png/.svg, per "
          "budget aggregates_<b>, profiles_<b> and improvement_<b> .png/.svg, tables.md/.csv/.tex, "
          "aggregates.csv, improvement.csv, wallclock.csv (+ .png/.svg when logged) and, when runs hold "
          "evals/<name>.json, generalization.md/.csv into --out. See docs/experiments.md.");
      sub.add_option("dirs", o->dirs, "Run or sweep folders")->required();
      sub.add_option("--out", o->out, "Report folder (created)")->required();
      sub.add_option("--at", o->at,
                     "Frame budgets, comma-separated (1e5,2.5e5,5e5): each run's last eval at or below each; "
                     "'last' or 0 = each run's last eval (the default)");
      sub.add_option("--baseline", o->baseline,
                     "Agent label the others are compared with (probability of improvement; default dreamerv3 "
                     "when present)");
      sub.add_option("--metric", o->metrics, "Also plot this logged metric per task (train_return, model_loss, ...; "
                                             "repeatable)");
      sub.add_option("--score-low", o->score_low, "Normalised score = (return - low) / (high - low)")
          ->capture_default_str();
      sub.add_option("--score-high", o->score_high, "See --score-low (DMC returns lie in [0, 1000])")
          ->capture_default_str();
      sub.add_option("--score-range", o->score_ranges,
                     "A task's own range, TASK=LOW:HIGH (e.g. cartpole_swingup=0:900; repeatable)");
      sub.add_option("--resamples", o->resamples, "Bootstrap resamples (rliable's default)")
          ->check(CLI::PositiveNumber)
          ->capture_default_str();
      sub.add_option("--bootstrap-seed", o->seed, "Bootstrap seed")->capture_default_str();
      sub.add_option("--confidence", o->confidence, "Confidence level of the intervals")->capture_default_str();
      sub.add_option("--band", o->band,
                     "Learning-curve band: ci (bootstrap CI of the mean) or se (mean +/- standard error, as the "
                     "HRSSM paper)")
          ->check(CLI::IsMember({"ci", "se"}))
          ->capture_default_str();
      sub.add_option("--x-axis", o->x_axis, "x axis of the learning and sample-efficiency curves")
          ->check(CLI::IsMember({"frames", "gradient_steps"}))
          ->capture_default_str();
      return [o] { return run(*o); };
    });

}  // namespace
}  // namespace hrssm::cli
