// `hrssm report`: learning curves, aggregate scores with bootstrap intervals, per-task tables,
// wall-clock and an index.html for runs and sweeps (see report/report.h for the files).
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
  double at = 0.0;  // 0 = each run's last eval
  std::string baseline;
  double score_low = 0.0, score_high = 1000.0;
  int resamples = 2000;
  uint64_t seed = 0;
  double confidence = 0.95;
  std::vector<std::string> metrics;
};

int run(const ReportCommandOptions& o) {
  if (!(o.score_high > o.score_low)) throw UsageError("--score-high must be above --score-low");
  if (!(o.confidence > 0.0 && o.confidence < 1.0)) throw UsageError("--confidence must lie in (0, 1)");
  std::vector<fs::path> paths(o.dirs.begin(), o.dirs.end());
  const std::vector<report::RunData> runs = report::load_runs(paths, env::canonical_task_name);
  report::ReportOptions ro;
  if (o.at > 0.0) ro.at = o.at;
  ro.baseline = o.baseline;
  ro.normalisation.default_range = {o.score_low, o.score_high};
  ro.bootstrap = {o.resamples, o.seed, o.confidence};
  ro.metrics = o.metrics;
  std::fprintf(stderr, "hrssm report: %zu runs, %d bootstrap resamples\n", runs.size(), o.resamples);
  const report::ReportResult result = report::write_report(runs, ro, o.out);
  nlohmann::json j = {{"out", o.out},          {"runs", result.runs}, {"skipped", result.skipped},
                      {"groups", result.groups}, {"files", result.files},
                      {"index", (fs::path(o.out) / "index.html").string()}};
  std::printf("%s\n", j.dump().c_str());
  return 0;
}

CommandRegistration reg(
    "report", "Curves, IQM/mean/median/optimality gap with bootstrap CIs, tables and index.html for runs and sweeps",
    [](CLI::App& sub) {
      auto o = std::make_shared<ReportCommandOptions>();
      sub.footer(
          "Every folder below the given ones that holds config.yaml and metrics.jsonl is a run; runs are grouped "
          "by label (the agent, or the sweep's agent + --vary values) and training distraction. Writes "
          "index.html, summary.json, curves_<task>.png/.svg, tables.md/.csv/.tex, aggregates.csv, wallclock.csv "
          "and wallclock.png/.svg into --out.");
      sub.add_option("dirs", o->dirs, "Run or sweep folders")->required();
      sub.add_option("--out", o->out, "Report folder (created)")->required();
      sub.add_option("--at", o->at, "Frame budget: each run's last eval at or below it (0 = each run's last eval)")
          ->check(CLI::NonNegativeNumber)
          ->capture_default_str();
      sub.add_option("--baseline", o->baseline,
                     "Agent label the others are compared with (probability of improvement; default dreamerv3 "
                     "when present)");
      sub.add_option("--metric", o->metrics, "Also plot this logged metric per task (train_return, model_loss, ...; "
                                             "repeatable)");
      sub.add_option("--score-low", o->score_low, "Normalised score = (return - low) / (high - low)")
          ->capture_default_str();
      sub.add_option("--score-high", o->score_high, "See --score-low (DMC returns lie in [0, 1000])")
          ->capture_default_str();
      sub.add_option("--resamples", o->resamples, "Bootstrap resamples")->check(CLI::PositiveNumber)->capture_default_str();
      sub.add_option("--bootstrap-seed", o->seed, "Bootstrap seed")->capture_default_str();
      sub.add_option("--confidence", o->confidence, "Confidence level of the intervals")->capture_default_str();
      return [o] { return run(*o); };
    });

}  // namespace
}  // namespace hrssm::cli
