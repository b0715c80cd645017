// What a report reads from a run directory: its settings (config.yaml), its metrics
// (metrics.jsonl), for runs of a sweep the label the sweep gave it (sweep-run.json), and the
// evaluations `hrssm eval --out evals/<name>.json` saved in it.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "report/curves.h"

namespace hrssm::report {

// One `hrssm eval` result saved as <run>/evals/<name>.json.
struct EvalSummary {
  std::string name;         // the file's stem: the eval setting ("video-unseen", "none", ...)
  double mean = 0.0;        // mean return over its episodes
  double std_dev = 0.0;
  int episodes = 0;
  std::string distraction;  // its description of the eval distraction
  double frames = 0.0;      // the checkpoint's env frames (NaN when not given)
};

struct RunData {
  std::filesystem::path dir;
  std::string agent, task, distraction;  // distraction: the training mode
  int64_t seed = 0;
  std::string label;                     // what the report compares: the sweep's label, else the agent
  // Per metric name, its logged values against env frames ("eval_return", "train_return",
  // "model_loss", ...), in strictly increasing frames. "eval_gradient_steps": the gradient steps
  // logged on each eval's own row (a train row at the same frame may log more: it comes after).
  std::map<std::string, EvalRun> series;
  std::vector<EvalSummary> eval_summaries;  // sorted by name

  const EvalRun& evals() const;  // series["eval_return"] (empty when the run has no eval yet)
  // The mean of a metric over the run's rows that carry it; NaN when none does.
  double mean_of(const std::string& metric) const;
};

// Every run directory (one holding both config.yaml and metrics.jsonl) at or below each path,
// sorted by label, distraction, task, seed. UsageError for a path that does not exist, one
// that holds no run, or a run whose files cannot be read (naming the file).
// `task_name` maps a config's task to the name runs are grouped by (the CLI passes the task
// registry's canonical name, so "cartpole_swingup" and "dmc_cartpole_swingup" are one task).
using TaskName = std::function<std::string(const std::string&)>;
std::vector<RunData> load_runs(const std::vector<std::filesystem::path>& paths, const TaskName& task_name = {});

// One run's metrics.jsonl. A resumed run may log frames again that an earlier process already
// logged (it continues from its last checkpoint): the later rows replace the earlier ones from
// that frame on.
std::map<std::string, EvalRun> read_metrics(const std::filesystem::path& metrics_file);

// Every <run>/evals/*.json; UsageError naming a file that is not such a JSON object with a
// numeric "mean".
std::vector<EvalSummary> read_eval_summaries(const std::filesystem::path& run_dir);

}  // namespace hrssm::report
